"""A folder of images and one CSV of points (``data=points_csv``): the generic layout.

Layout::

    <root>/images/...          the frames, any size and format (subfolders: one sequence each)
    <root>/points.csv          header row image,x,y[,split]; one row per person

- ``image``: the file's path under ``images/`` (``0001.jpg``, ``flight_a/0001.jpg``);
  ``x``, ``y``: the person's point in the image's pixels (plain decimal numbers).
- An image with no people: a row with the image and empty ``x`` and ``y`` (``0003.jpg,,``).
  An image under ``images/`` with no row at all counts as no people too, with one warning
  that counts such images (a row with empty x and y says it on purpose and silences it).
- ``split`` (optional): ``train``, ``val`` or ``test``, the same on every row of an image.
  Without the column every split is the whole folder (evaluating or fine-tuning on one folder);
  with it, an image without rows has no split and is left out, with the same warning.
- Other columns are ignored. Bad rows raise a DataError naming the file and the line; an image
  listed but missing from ``images/`` is an error too (``data.on_error=skip`` leaves it out
  with a warning). Image stems must be unique: evaluation names frames by stem.

Sequences are the folders under ``images/`` (``images`` for the files at its top); a frame's
number is its position in the sorted files of its sequence. The labels-only mode
(:func:`points_csv_labels`, for scoring prediction files) reads the CSV and lists
``images/`` without decoding any image; without ``images/`` the CSV alone names the frames.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from dotloc.data.frames import FrameLabels, FrameRecord
from dotloc.data.images import IMAGE_SUFFIXES
from dotloc.data.issues import warn
from dotloc.data.labels import parse_number, read_points, warn_duplicates
from dotloc.data.split_dataset import ReadOptions, SplitDataset, keep_frames
from dotloc.data.upcount import report_problems
from dotloc.errors import ConfigError, DataError

SPLITS = ("train", "val", "test")
CSV_NAME = "points.csv"
IMAGES = "images"
COLUMNS = ("image", "x", "y")
_FLOAT32_MAX = float(np.finfo(np.float32).max)
_SHOWN = 5  # image names shown in a warning

LAYOUT = """\
  <root>/images/...      the frames (any size; subfolders are sequences)
  <root>/points.csv      header image,x,y[,split]; one row per person, 'name,,' for none"""


def missing_root_message(root: Path) -> str:
    """What to tell a user whose points_csv root does not exist."""
    return (
        f"points_csv dataset not found at {root}: point data.root at a folder that holds\n"
        f"{LAYOUT}\n(docs/datasets.md describes the CSV)."
    )


@dataclass(frozen=True)
class CsvFrame:
    """One image of the folder: its path under ``images/``, split and points."""

    name: str
    split: str | None
    points: np.ndarray
    listed: bool


@dataclass(frozen=True)
class PointsIndex:
    """What ``points.csv`` and ``images/`` say: every frame, and whether splits are given."""

    root: Path
    frames: tuple[CsvFrame, ...]
    has_split: bool
    missing: tuple[str, ...]  # listed in the CSV, not under images/ (when it exists)

    def select(self, split: str) -> list[CsvFrame]:
        """The frames of ``split`` (all of them without a split column)."""
        return [f for f in self.frames if not self.has_split or f.split == split]


def _header(row: list[str], path: Path) -> dict[str, int]:
    names = [cell.strip().lower() for cell in row]
    columns = {name: i for i, name in reversed(list(enumerate(names)))}
    absent = [c for c in COLUMNS if c not in columns]
    if absent:
        raise DataError(
            f"{path}, line 1: the header row must name the columns image,x,y (and optionally "
            f"split); got {','.join(row)!r}, without {', '.join(absent)}"
        )
    return columns


def _image_name(text: str, path: Path, number: int) -> str:
    name = text.strip().replace("\\", "/")
    pure = PurePosixPath(name)
    if not name or pure.is_absolute() or ".." in pure.parts or name.endswith("/"):
        raise DataError(
            f"{path}, line {number}: image {text!r} must be a file's path under {IMAGES}/ "
            "(e.g. 0001.jpg or flight_a/0001.jpg)"
        )
    return str(pure)


def _point(row: list[str], columns: dict[str, int], path: Path, number: int) -> tuple | None:
    """The row's (x, y), or None for an image-without-people row (empty x and y)."""
    x_text, y_text = (row[columns[c]].strip() if columns[c] < len(row) else "" for c in ("x", "y"))
    if not x_text and not y_text:
        return None
    try:
        if not x_text or not y_text:
            raise ValueError("give both x and y, or neither for an image with no people")
        x, y = parse_number(x_text), parse_number(y_text)
    except ValueError as error:
        raise DataError(f"{path}, line {number}: {error} (row {','.join(row)!r})") from None
    if max(abs(x), abs(y)) > _FLOAT32_MAX:
        raise DataError(f"{path}, line {number}: coordinate out of range ({','.join(row)!r})")
    return x, y


def _read_csv(path: Path) -> tuple[dict[str, tuple[list, list]], dict[str, tuple[str, int]], bool]:
    """name -> [(x, y), ...] and [line numbers], name -> (split, first line), has a split column."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DataError(
            f"{path} not found: a points_csv root holds\n{LAYOUT}\n(docs/datasets.md)"
        ) from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(f"cannot read {path}: {error}") from None
    rows = csv.reader(text.splitlines())
    header = next(rows, None)
    if header is None:
        raise DataError(f"{path}: empty file; the first row names the columns image,x,y[,split]")
    columns = _header(header, path)
    has_split = "split" in columns
    points: dict[str, tuple[list, list]] = {}
    splits: dict[str, tuple[str, int]] = {}
    for number, row in enumerate(rows, start=2):
        if not any(cell.strip() for cell in row):
            continue
        if columns["image"] >= len(row):
            raise DataError(f"{path}, line {number}: no image column in {','.join(row)!r}")
        name = _image_name(row[columns["image"]], path, number)
        point = _point(row, columns, path, number)
        xy, lines = points.setdefault(name, ([], []))
        if point is not None:
            xy.append(point)
            lines.append(number)
        if has_split:
            split = row[columns["split"]].strip() if columns["split"] < len(row) else ""
            if split not in SPLITS:
                raise DataError(
                    f"{path}, line {number}: split {split!r} of {name}; use one of "
                    f"{', '.join(SPLITS)}"
                )
            first = splits.setdefault(name, (split, number))
            if first[0] != split:
                raise DataError(
                    f"{path}, line {number}: {name} is in the {split} split here but in the "
                    f"{first[0]} split on line {first[1]}; an image belongs to one split"
                )
    return points, splits, has_split


def _list_images(folder: Path) -> list[str]:
    files = (p for p in folder.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file())
    return sorted(p.relative_to(folder).as_posix() for p in files)


def _warn_unlisted(unlisted: list[str], path: Path, has_split: bool) -> None:
    if not unlisted:
        return
    shown = ", ".join(unlisted[:_SHOWN]) + (", ..." if len(unlisted) > _SHOWN else "")
    if has_split:
        what = "so no split: they are left out of every split"
        fix = "a row with the image, empty x and y, and its split"
    else:
        what = "they count as frames with no people"
        fix = "a row with the image and empty x and y (e.g. 'name.jpg,,')"
    warn(
        f"{path}: {len(unlisted)} image(s) under {path.parent / IMAGES} have no row, {what} "
        f"({shown}); add {fix} for each image without people to say so"
    )


def _check_stems(names: Sequence[str], path: Path) -> None:
    seen: dict[str, str] = {}
    for name in names:
        stem = PurePosixPath(name).stem
        if stem in seen:
            raise DataError(
                f"{path}: {IMAGES}/{seen[stem]} and {IMAGES}/{name} share the stem {stem!r}; "
                "evaluation and prediction files (<stem>_loc.txt) name frames by stem, so "
                "rename one of them"
            )
        seen[stem] = name


def read_index(root: str | Path) -> PointsIndex:
    """Read ``<root>/points.csv`` and list ``<root>/images/`` (no image is decoded).

    Raises:
        DataError: the root or the CSV is missing, the header or a row is malformed (naming
            the file and line), or two images share a stem.
    """
    root = Path(root)
    if not root.is_dir():
        raise DataError(missing_root_message(root))
    path = root / CSV_NAME
    points, splits, has_split = _read_csv(path)
    folder = root / IMAGES
    present = _list_images(folder) if folder.is_dir() else None
    missing = [] if present is None else sorted(set(points) - set(present))
    unlisted = [] if present is None else sorted(set(present) - set(points))
    _warn_unlisted(unlisted, path, has_split)
    frames = []
    for name in sorted(set(points) | set(unlisted)):
        xy, lines = points.get(name, ([], []))
        array = np.asarray(xy, dtype=np.float32).reshape(-1, 2)
        warn_duplicates(array, f"{path} ({name})", lines)
        split = splits[name][0] if name in splits else None
        frames.append(CsvFrame(name, split, array, name in points))
    _check_stems([f.name for f in frames], path)
    return PointsIndex(root, tuple(frames), has_split, tuple(missing))


def _sequence(name: str) -> str:
    parent = PurePosixPath(name).parent
    return IMAGES if str(parent) == "." else str(parent)


def _numbered(frames: list[CsvFrame]) -> list[tuple[CsvFrame, str, int]]:
    """(frame, sequence, frame number within the sequence) in sorted order."""
    counts: dict[str, int] = {}
    out = []
    for frame in sorted(frames, key=lambda f: f.name):
        sequence = _sequence(frame.name)
        out.append((frame, sequence, counts.get(sequence, 0)))
        counts[sequence] = counts.get(sequence, 0) + 1
    return out


def _check_split(split: str) -> None:
    if split not in SPLITS:
        raise ConfigError(f"points_csv split {split!r}: choose one of {SPLITS}")


def points_csv_records(
    root: str | Path, split: str, on_error: str = "raise", every_nth: int = 1
) -> list[FrameRecord]:
    """The frames of one split with their points (:attr:`FrameRecord.points`), sorted by path.

    ``on_error``: ``raise`` a DataError for an image the CSV lists that is not under
    ``images/``; ``skip`` leaves such images out with one warning naming them and their count.
    ``every_nth``: keep every n-th of the frames kept
    (:func:`~dotloc.data.split_dataset.keep_frames`).
    """
    _check_split(split)
    index = read_index(root)
    folder = index.root / IMAGES
    if not folder.is_dir():
        raise DataError(f"{folder}: folder not found; a points_csv root holds\n{LAYOUT}")
    if split == "train" and not index.has_split:
        warn(
            f"{index.root / CSV_NAME} has no split column: train, val and test are all "
            f"{len(index.frames)} image(s), so validation and test score the training images; "
            "add a split column (train, val or test) to hold images out"
        )
    missing = set(index.missing)
    problems = [
        f"{index.root / CSV_NAME}: image {f.name} is listed but {folder / f.name} does not exist"
        for f in index.select(split)
        if f.name in missing
    ]
    report_problems(problems, on_error, f"points_csv {split}")
    kept = [f for f in index.select(split) if f.name not in missing]
    records = [
        FrameRecord(folder / f.name, None, sequence, 0, number, math.nan, points=f.points)
        for f, sequence, number in _numbered(kept)
    ]
    return keep_frames(records, every_nth)


def points_csv_labels(root: str | Path, split: str) -> list[FrameLabels]:
    """The labels-only mode: the split's frames and points from the CSV (and the listing of
    ``images/``, when it exists), no image read; listed images that are missing keep their
    points (prediction files need no image).

    Raises:
        DataError: as :func:`read_index`, or the split holds no image.
    """
    _check_split(split)
    index = read_index(root)
    frames = [
        FrameLabels(PurePosixPath(f.name).stem, sequence, number, f.points)
        for f, sequence, number in _numbered(index.select(split))
    ]
    if not frames:
        raise DataError(
            f"{index.root / CSV_NAME}: no image of the {split} split; nothing to evaluate."
        )
    return frames


class PointsCsvDataset(SplitDataset):
    """One split of a folder + CSV dataset as raw samples (see :mod:`dotloc.data.frames`).

    Args:
        root, split: as :func:`points_csv_records`.
        options: how to read it (:class:`~dotloc.data.split_dataset.ReadOptions`: ``on_error``
            as :func:`points_csv_records` takes it, ``every_nth``, ``max_samples``,
            ``frame_size``, ``on_size_mismatch``, ``issues``).
        fields: fields of ``options`` set by name (``every_nth=2``, ``on_error="skip"``).
    """

    def __init__(
        self, root: str | Path, split: str, options: ReadOptions | None = None, **fields: Any
    ) -> None:
        read = ReadOptions.of(options, fields)
        records = points_csv_records(root, split, read.on_error)
        super().__init__(records, read_points, f"points_csv/{split}", read)
