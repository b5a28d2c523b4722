"""Head-point label files: UP-COUNT text rows, DroneCrowd ``.mat`` files, clipping to the frame.

Points are float32 arrays (N, 2) of x (column), y (row) in image pixels, a pixel's centre at its
integer coordinates (OpenCV / albumentations), so a point inside the frame of a W x H image has
0 <= x <= W - 1 and 0 <= y <= H - 1.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from dotloc.errors import DataError

_FLOAT32_MAX = float(np.finfo(np.float32).max)
_REAL = "iuf"  # integer or float arrays; complex or boolean ones are not coordinates
_MAT_LAYOUTS = (
    "an N x 2 array of (x, y), an empty array, or a MATLAB struct whose points are "
    "image_info[0,0][0,0][0][:, :2] (scipy.io.loadmat indexing)"
)


def read_points(path: str | Path) -> np.ndarray:
    """Read an UP-COUNT label file: one ``x y`` row per head (commas allowed, blank lines skipped).

    An empty file is valid (no people) and gives a (0, 2) array.

    Raises:
        DataError: the file is missing or unreadable, or a row is not two finite numbers; the
            message names the file and the line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DataError(f"label file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(f"cannot read label file {path}: {error}") from None
    rows: list[tuple[float, float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.replace(",", " ").split()
        if not fields:
            continue
        if len(fields) != 2:
            raise DataError(
                f"{path}, line {number}: expected two numbers 'x y', got {line.strip()!r}"
            )
        try:
            x, y = float(fields[0]), float(fields[1])
        except ValueError:
            raise DataError(
                f"{path}, line {number}: expected two numbers 'x y', got {line.strip()!r}"
            ) from None
        if not (np.isfinite(x) and np.isfinite(y)):
            raise DataError(
                f"{path}, line {number}: coordinate is not finite ({line.strip()!r}); fix or "
                "remove the row"
            )
        if max(abs(x), abs(y)) > _FLOAT32_MAX:  # would become inf as float32
            raise DataError(
                f"{path}, line {number}: coordinate out of range ({line.strip()!r}); fix or "
                "remove the row"
            )
        rows.append((x, y))
    return np.asarray(rows, dtype=np.float32).reshape(-1, 2)


def read_mat_points(path: str | Path) -> np.ndarray:
    """Read a DroneCrowd ground-truth ``.mat`` file (variable ``image_info``) in any of its shapes.

    Raises:
        DataError: the file is missing or not a MAT file, ``image_info`` is absent or of another
            structure, or a point is not finite; the message names the file.
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"ground-truth file not found: {path}")
    try:
        content = scipy.io.loadmat(str(path))
    except Exception as error:  # noqa: BLE001 - scipy raises MatReadError, OSError, IndexError,
        # ValueError... depending on where a file is cut or what it holds
        raise DataError(f"cannot read MAT file {path}: {error}") from None
    if "image_info" not in content:
        variables = sorted(k for k in content if not k.startswith("__"))
        raise DataError(
            f"{path}: no variable 'image_info' (found {variables}); expected {_MAT_LAYOUTS}"
        )
    info = content["image_info"]
    points = _mat_points(info)
    if points is None:
        raise DataError(
            f"{path}: 'image_info' has an unexpected structure (dtype {info.dtype}, shape "
            f"{info.shape}); expected {_MAT_LAYOUTS}"
        )
    bad = np.flatnonzero(~(np.isfinite(points) & (np.abs(points) <= _FLOAT32_MAX)).all(axis=1))
    if bad.size:
        raise DataError(
            f"{path}: point {int(bad[0])} of 'image_info' is not finite or out of range "
            f"({points[bad[0]].tolist()}); "
            f"{bad.size} such point(s) in all"
        )
    return points.astype(np.float32)


def _mat_points(info: np.ndarray) -> np.ndarray | None:
    """Points of one of the three ``image_info`` shapes, or None for anything else."""
    if info.dtype != object and info.dtype.names is None:
        if info.size == 0:
            return np.zeros((0, 2), dtype=np.float32)
        if info.ndim == 2 and info.shape[1] == 2 and info.dtype.kind in _REAL:
            return info.astype(np.float64)
        return None
    try:
        location = info[0, 0][0, 0][0]
    except (IndexError, KeyError, TypeError, ValueError):
        return None
    if not isinstance(location, np.ndarray) or location.dtype == object:
        return None
    if location.size == 0:
        return np.zeros((0, 2), dtype=np.float32)
    if location.ndim != 2 or location.shape[1] < 2 or location.dtype.kind not in _REAL:
        return None
    return location[:, :2].astype(np.float64)


def clip_points(points: np.ndarray, width: int, height: int) -> tuple[np.ndarray, int, float]:
    """Clip points into the frame ``[0, width - 1] x [0, height - 1]``.

    Returns:
        The clipped points, how many were outside, and how far (pixels) the farthest one was.
    """
    low = np.zeros(2, dtype=np.float32)
    high = np.array([width - 1, height - 1], dtype=np.float32)
    clipped = np.clip(points, low, high)
    distance = np.abs(points - clipped).max(axis=1) if len(points) else np.zeros(0)
    outside = int(np.count_nonzero(distance > 0))
    return clipped.astype(np.float32), outside, float(distance.max()) if outside else 0.0
