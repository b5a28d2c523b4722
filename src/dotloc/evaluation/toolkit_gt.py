"""Ground truth in the evaluation toolkit's layout: one ``<seq>.mat`` per sequence.

Each file holds ``anno``, rows ``frame, id, x1, y1, x2, y2`` (a 20 x 20 box around each head;
the point is the box centre). UP-COUNT's frames are 0-based and equal the ``FFFF`` field of the
image names; DroneCrowd's are 0-based while its image names count from 1 (``frame_offset=1``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from scipy.io import loadmat
from scipy.io.matlab import MatReadError

from dotloc.errors import DataError


def read_toolkit_anno(path: os.PathLike | str, frame_offset: int = 0) -> dict[int, np.ndarray]:
    """Frame number (+ ``frame_offset``) -> (N, 2) box centres of one toolkit ``.mat`` file.

    Frames without rows (no people) are absent from the result.
    """
    path = Path(path)
    try:
        anno = loadmat(path)["anno"]
    except FileNotFoundError:
        raise DataError(f"{path}: ground-truth file not found.") from None
    except KeyError:
        raise DataError(
            f"{path}: no 'anno' variable; expected the toolkit's ground-truth layout."
        ) from None
    except (MatReadError, ValueError, TypeError, OSError) as exc:
        raise DataError(f"{path}: cannot be read as a MATLAB file ({exc}).") from None
    anno = np.asarray(anno, dtype=np.float64)
    if anno.size == 0:
        return {}
    if anno.ndim != 2 or anno.shape[1] < 6:
        raise DataError(
            f"{path}: 'anno' must have rows frame, id, x1, y1, x2, y2; got shape {anno.shape}."
        )
    if not np.isfinite(anno[:, :6]).all():
        raise DataError(f"{path}: 'anno' holds NaN or inf.")
    frames = anno[:, 0].astype(np.int64)
    centres = (anno[:, 2:4] + anno[:, 4:6]) / 2
    order = np.argsort(frames, kind="stable")
    frames, centres = frames[order], centres[order]
    cuts = np.flatnonzero(np.diff(frames)) + 1
    return {
        int(f[0]) + frame_offset: c for f, c in zip(np.split(frames, cuts), np.split(centres, cuts))
    }
