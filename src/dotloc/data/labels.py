"""Head-point label files: UP-COUNT text rows, DroneCrowd ``.mat`` files, clipping to the frame.

Points are float32 arrays (N, 2) of x (column), y (row) in image pixels, a pixel's centre at its
integer coordinates (OpenCV / albumentations), so a point inside the frame of a W x H image has
0 <= x <= W - 1 and 0 <= y <= H - 1.

Numbers are read strictly (:func:`parse_number`): plain decimal text such as ``12``, ``-3.5``
or ``1.2e3``. Python's ``float`` also takes ``2_3_5.06`` (235.06), ``nan``, ``inf``, ``1e999``
(inf) and non-ASCII digits; a label holding any of them is refused, naming the file and line.
Points repeated on the same pixel are kept (the evaluation toolkit counts every row) but warned
about (:func:`warn_duplicates`), since a label file with every row twice scores as twice the
people. In a set that dotloc's synthetic generator wrote (its manifest at the set's root), two
heads may lie within a pixel on purpose: people walk on without avoiding each other and both
are labelled (:mod:`dotloc.data.synthetic.crowd`). There only rows that repeat an earlier row's
coordinates exactly are warned about.
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import numpy as np
import scipy.io

from dotloc.data.issues import warn
from dotloc.data.synthetic.manifest import GENERATOR, MANIFEST, read_manifest
from dotloc.errors import DataError

_FLOAT32_MAX = float(np.finfo(np.float32).max)
_REAL = "iuf"  # integer or float arrays; complex or boolean ones are not coordinates
_MAT_LAYOUTS = (
    "an N x 2 array of (x, y), an empty array, or a MATLAB struct whose points are "
    "image_info[0,0][0,0][0][:, :2] (scipy.io.loadmat indexing)"
)


_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NUMBER_HELP = "plain decimal numbers such as 12, -3.5 or 1.2e3"


def parse_number(text: str) -> float:
    """A finite float from plain decimal text (``12``, ``-3.5``, ``.5``, ``1.2e3``).

    Raises:
        ValueError: with the reason, for anything else Python's ``float`` would take or not:
            underscores (``2_3_5.06``), NaN / infinity, hexadecimal, non-ASCII digits, a value
            that overflows (``1e999``), or text that is no number at all.
    """
    if _DECIMAL.fullmatch(text):
        value = float(text)
        if np.isfinite(value):
            return value
        raise ValueError(f"number out of range (overflows to inf) {text!r}; values must be finite")
    lowered = text.lower().lstrip("+-")
    advice = f"expected {_NUMBER_HELP}"
    if "_" in text:
        reason = "underscore in"
        try:
            advice = f"Python would read it as {float(text)!r}; underscores are not accepted, {advice}"
        except ValueError:
            pass
    elif lowered in ("nan", "inf", "infinity"):
        reason, advice = "NaN or inf in", "values must be finite"
    elif lowered.startswith("0x"):
        reason = "hexadecimal number"
    elif any(not c.isascii() for c in text):
        reason = "non-ASCII characters in"
    else:
        reason = "non-numeric value"
    raise ValueError(f"{reason} {text!r}; {advice}")


def duplicate_count(points: np.ndarray, exact: bool = False) -> tuple[int, int]:
    """How many points repeat the pixel of an earlier one (coordinates rounded to the nearest
    integer, a pixel's centre; with ``exact``, the very coordinates), and the index of the first
    such point (-1 if none)."""
    if len(points) < 2:
        return 0, -1
    pixels = np.asarray(points, dtype=np.float64)[:, :2]
    if not exact:
        pixels = np.rint(pixels)
    _, first = np.unique(pixels, axis=0, return_index=True)
    repeated = np.ones(len(points), dtype=bool)
    repeated[first] = False
    where = np.flatnonzero(repeated)
    return int(where.size), int(where[0]) if where.size else -1


def generated_label_file(path: str | Path) -> bool:
    """Whether ``path`` is a label file (``<root>/labels/<seq>/<frame>.txt``) of a set that
    dotloc's synthetic generator wrote: ``<root>`` holds the generator's manifest."""
    parents = Path(path).parents
    return len(parents) > 2 and parents[1].name == "labels" and _generated_root(str(parents[2]))


@functools.lru_cache(maxsize=64)
def _generated_root(root: str) -> bool:
    if not (Path(root) / MANIFEST).is_file():
        return False
    try:
        return read_manifest(root).get("generator") == GENERATOR
    except DataError:  # unreadable: not known to be the generator's
        return False


def warn_duplicates(points: np.ndarray, path: str | Path, rows: list[int] | None = None) -> int:
    """Warn (a :class:`~dotloc.data.issues.DataWarning` naming ``path``) when points repeat a
    pixel; they are kept. ``rows`` maps point indices to line numbers. Returns the count.

    In a generated set (:func:`generated_label_file`) heads within a pixel are the generator's
    truth (people passing each other), so only exactly repeated coordinates count there."""
    exact = generated_label_file(path)
    count, first = duplicate_count(points, exact=exact)
    if count:
        x, y = (float(v) for v in np.asarray(points)[first, :2])
        where = f"line {rows[first]}" if rows is not None else f"point {first}"
        what = "the coordinates" if exact else "the pixel"
        warn(
            f"{path}: {count} of {len(points)} point(s) repeat {what} of an earlier point "
            f"(first at {where}: {x:g} {y:g}). They are kept and each counts as a person, in "
            "training and in evaluation (the evaluation toolkit counts every row); remove the "
            "repeated rows if they are duplicates"
        )
    return count


def read_points(path: str | Path) -> np.ndarray:
    """Read an UP-COUNT label file: one ``x y`` row per head (commas allowed, blank lines skipped).

    An empty file is valid (no people) and gives a (0, 2) array.

    Raises:
        DataError: the file is missing or unreadable, or a row is not two plain decimal
            numbers (:func:`parse_number`); the message names the file and the line.

    Points repeating a pixel are kept, with a warning (:func:`warn_duplicates`).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a BOM is dropped, as in split files
    except FileNotFoundError:
        raise DataError(f"label file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(f"cannot read label file {path}: {error}") from None
    rows: list[tuple[float, float]] = []
    lines: list[int] = []
    for number, line in enumerate(text.splitlines(), start=1):
        fields = line.replace(",", " ").split()
        if not fields:
            continue
        if len(fields) != 2:
            raise DataError(
                f"{path}, line {number}: expected two numbers 'x y', got {line.strip()!r}"
            )
        try:
            x, y = parse_number(fields[0]), parse_number(fields[1])
        except ValueError as error:
            raise DataError(
                f"{path}, line {number}: {error} (row {line.strip()!r}); fix or remove the row"
            ) from None
        if max(abs(x), abs(y)) > _FLOAT32_MAX:  # would become inf as float32
            raise DataError(
                f"{path}, line {number}: coordinate out of range ({line.strip()!r}); fix or "
                "remove the row"
            )
        rows.append((x, y))
        lines.append(number)
    points = np.asarray(rows, dtype=np.float32).reshape(-1, 2)
    warn_duplicates(points, path, lines)
    return points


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
    points = points.astype(np.float32)
    warn_duplicates(points, path)
    return points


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
