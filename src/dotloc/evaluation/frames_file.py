"""``test_frames.npz``: the ground truth and predictions of one evaluation, to score it again.

A run keeps its test frames beside ``metrics.json`` so that intervals (a bootstrap over test
images) and paired comparisons between runs can be computed later from the records alone,
without the checkpoint or the dataset. One compressed NumPy archive:

- ``sequence``, ``frame``: (F,) the frame keys as text, ``key_is_int`` (F, 2) whether each was an int;
- ``gt`` (N, 2) and ``gt_offsets`` (F + 1,): points per frame, x y in original pixels;
- ``pred`` (M, 3) and ``pred_offsets`` (F + 1,): x, y, confidence per frame;
- ``image_size`` (F, 2): width, height (0 when unknown).
"""

from __future__ import annotations

import os
import zipfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from dotloc.errors import DataError
from dotloc.evaluation.frames import Frame

FRAMES_FILE = "test_frames.npz"


def frames_file_name(stage: str = "test") -> str:
    """A run's frames file of one test stage: ``test_frames.npz``, ``test_held_out_frames.npz``."""
    return f"{stage}_frames.npz"
KEYS = ("sequence", "frame", "key_is_int", "gt", "gt_offsets", "pred", "pred_offsets", "image_size")


def _offsets(arrays: list[np.ndarray]) -> np.ndarray:
    return np.concatenate([[0], np.cumsum([len(a) for a in arrays])]).astype(np.int64)


def write_frames(path: str | os.PathLike, frames: Iterable[Frame]) -> Path:
    """Write ``frames`` to ``path`` (a ``.npz``), through a temporary file renamed into place."""
    frames = list(frames)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    gts = [f.gt for f in frames]
    preds = [f.pred for f in frames]
    arrays = {
        "sequence": np.array([str(f.sequence) for f in frames], dtype=str),
        "frame": np.array([str(f.frame) for f in frames], dtype=str),
        "key_is_int": np.array([[isinstance(f.sequence, (int, np.integer)), isinstance(f.frame, (int, np.integer))]
                                for f in frames], dtype=bool).reshape(-1, 2),
        "gt": np.concatenate([np.zeros((0, 2)), *gts]).astype(np.float64),
        "gt_offsets": _offsets(gts),
        "pred": np.concatenate([np.zeros((0, 3)), *preds]).astype(np.float64),
        "pred_offsets": _offsets(preds),
        "image_size": np.array([f.image_size or (0, 0) for f in frames], dtype=np.int64).reshape(-1, 2),
    }
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, path)
    return path


def read_frames(path: str | os.PathLike) -> list[Frame]:
    """The frames written by :func:`write_frames`; a DataError naming the file if it is not one."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in KEYS if k not in data.files]
            if missing:
                raise DataError(f"{path}: not a dotloc frames file (missing {', '.join(missing)}).")
            d = {k: data[k] for k in KEYS}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise DataError(f"{path}: cannot be read as a frames file ({exc}); write it again with eval.py.") from None
    n = len(d["sequence"])
    if not (len(d["gt_offsets"]) == len(d["pred_offsets"]) == n + 1):
        raise DataError(f"{path}: offsets do not match {n} frames; the file is damaged.")
    frames = []
    for i in range(n):
        seq_int, frame_int = d["key_is_int"][i]
        seq = int(d["sequence"][i]) if seq_int else str(d["sequence"][i])
        frame = int(d["frame"][i]) if frame_int else str(d["frame"][i])
        w, h = (int(v) for v in d["image_size"][i])
        frames.append(Frame(
            seq, frame,
            d["gt"][d["gt_offsets"][i]:d["gt_offsets"][i + 1]],
            d["pred"][d["pred_offsets"][i]:d["pred_offsets"][i + 1]],
            image_size=(w, h) if w > 0 and h > 0 else None,
        ))
    return frames
