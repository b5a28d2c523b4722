"""Prediction files of the evaluation toolkit (``<image stem>_loc.txt``) and simple label files.

A prediction file holds one ``x y confidence`` row per point (whitespace separated floats,
original frame pixels); an image without detections has an empty file. A label file holds
``x y`` rows. Both readers here accept blank lines and ``#`` comments; anything else
malformed (wrong number of columns, non-numeric text, NaN / inf, undecodable bytes) raises
:class:`~dotloc.errors.DataError` naming the file and line. Numbers are read strictly (:func:`dotloc.data.labels.parse_number`): Python's ``float`` would take
``2_3_5.06`` as 235.06, ``1e999`` as inf and non-ASCII digits, all refused here. Label rows
that repeat a pixel are kept (the toolkit counts them) with a warning naming the file.

An UP-COUNT label tree ``labels/<seq>/<stem>.txt`` is read by the UP-COUNT reader alone
(:func:`dotloc.data.upcount.read_label_tree`, re-exported here), as training and evaluation
read it.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np

from dotloc.data.labels import parse_number, warn_duplicates
from dotloc.data.registry import parse_frame_name
from dotloc.data.upcount import read_label_tree
from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame, Key
from dotloc.user_files import read_user_bytes

PathLike = os.PathLike | str
Missing = Literal["error", "empty", "skip"]
MISSING_POLICIES = ("error", "empty", "skip")
PREDICTION_SUFFIX = "_loc.txt"

__all__ = [  # parse_frame_name and read_label_tree are the data readers', re-exported here
    "MISSING_POLICIES",
    "PREDICTION_SUFFIX",
    "LoadReport",
    "load_frames",
    "parse_frame_name",
    "prediction_path",
    "read_label_file",
    "read_label_tree",
    "read_point_file",
    "read_prediction_file",
    "write_prediction_dir",
    "write_prediction_file",
]


def read_point_file(
    path: PathLike, columns: int, duplicates_warning: bool = False
) -> np.ndarray:
    """Rows of ``columns`` finite floats from a text file, as a float64 array (N, columns).

    ``duplicates_warning``: warn when rows repeat the pixel (x, y) of an earlier row.
    """
    path = Path(path)
    raw = read_user_bytes(path, "point file")
    raw = raw.removeprefix(b"\xef\xbb\xbf")  # a UTF-8 BOM, as label and split files allow
    rows: list[list[float]] = []
    lines: list[int] = []
    for lineno, line_bytes in enumerate(raw.split(b"\n"), start=1):
        try:
            line = line_bytes.decode("utf-8")
        except UnicodeDecodeError:
            raise DataError(
                f"{path}:{lineno}: not UTF-8 text; expected {columns} numbers per row."
            ) from None
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        fields = text.replace(",", " ").split()  # commas separate as in label files
        if len(fields) != columns:
            raise DataError(
                f"{path}:{lineno}: expected {columns} columns, got {len(fields)} in {line.strip()!r}."
            )
        try:
            values = [parse_number(v) for v in fields]
        except ValueError as error:
            raise DataError(
                f"{path}:{lineno}: {error} (row {line.strip()!r})."
            ) from None
        rows.append(values)
        lines.append(lineno)
    if not rows:
        return np.zeros((0, columns), dtype=np.float64)
    out = np.asarray(rows, dtype=np.float64)
    if duplicates_warning:
        warn_duplicates(out, path, lines)
    return out


def read_prediction_file(path: PathLike) -> np.ndarray:
    """A ``<stem>_loc.txt`` file as a float64 array (N, 3) of x, y, confidence."""
    return read_point_file(path, 3)


def read_label_file(path: PathLike) -> np.ndarray:
    """An ``x y`` label file as a float64 array (N, 2); repeated pixels are warned about."""
    return read_point_file(path, 2, duplicates_warning=True)


def write_prediction_file(path: PathLike, pred: np.ndarray) -> Path:
    """Write (N, 3) predictions as ``x y confidence`` rows (shortest exact float text)."""
    path = Path(path)
    arr = np.asarray(pred, dtype=np.float64)
    if arr.size == 0:
        arr = np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise DataError(f"{path}: predictions must have shape (N, 3); got {tuple(arr.shape)}.")
    if not np.isfinite(arr).all():
        raise DataError(f"{path}: predictions hold NaN or inf; refusing to write them.")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(f"{x!r} {y!r} {c!r}\n" for x, y, c in arr.tolist()))
    return path


def prediction_path(pred_dir: PathLike, stem: str) -> Path:
    """Where the prediction file of image ``stem`` lives: ``<pred_dir>/<stem>_loc.txt``."""
    return Path(pred_dir) / f"{stem}{PREDICTION_SUFFIX}"


def write_prediction_dir(pred_dir: PathLike, predictions: Mapping[str, np.ndarray]) -> list[Path]:
    """Write one ``<stem>_loc.txt`` per image stem into ``pred_dir``."""
    return [
        write_prediction_file(prediction_path(pred_dir, stem), p) for stem, p in predictions.items()
    ]


@dataclass
class LoadReport:
    """What :func:`load_frames` found: missing prediction files and files without GT."""

    n_frames: int = 0
    missing: list[str] = field(default_factory=list)
    unexpected: list[str] = field(default_factory=list)

    @property
    def n_missing(self) -> int:
        """How many labelled images had no prediction file."""
        return len(self.missing)


def load_frames(
    gt: Mapping[str, np.ndarray],
    pred_dir: PathLike,
    missing: Missing = "error",
    parse_name: Callable[[str], tuple[Key, Key]] = parse_frame_name,
    image_sizes: Mapping[str, tuple[int, int]] | tuple[int, int] | None = None,
) -> tuple[list[Frame], LoadReport]:
    """Frames from ground truth (image stem -> (N, 2) points) and a prediction directory.

    Every stem of ``gt`` needs ``<pred_dir>/<stem>_loc.txt``. A missing file raises
    :class:`DataError` (``missing="error"``), counts as no detections (``"empty"``, with a
    warning), or drops the image and its GT (``"skip"``, with a warning; what the original
    toolkit port did). ``image_sizes`` (one (w, h), or per stem) enables relative thresholds.
    Prediction files of images not in ``gt`` are listed in ``report.unexpected``.
    """
    if missing not in MISSING_POLICIES:
        raise ConfigError(f"missing={missing!r} is not one of {MISSING_POLICIES}.")
    pred_dir = Path(pred_dir)
    if not pred_dir.is_dir():
        raise DataError(f"{pred_dir}: prediction directory not found.")
    report = LoadReport()
    frames: list[Frame] = []
    for stem in sorted(gt):
        path = prediction_path(pred_dir, stem)
        if path.is_file():
            pred = read_prediction_file(path)
        else:
            report.missing.append(stem)
            if missing != "empty":
                continue
            pred = np.zeros((0, 3))
        seq, frame = parse_name(stem)
        size = image_sizes.get(stem) if isinstance(image_sizes, Mapping) else image_sizes
        frames.append(Frame(seq, frame, gt[stem], pred, image_size=size, name=stem))
    if report.missing and missing == "error":
        shown = ", ".join(str(prediction_path(pred_dir, s)) for s in report.missing[:3])
        raise DataError(
            f"{report.n_missing} labelled image(s) have no prediction file, e.g. {shown}. "
            "Write an empty <stem>_loc.txt for images without detections, or pass "
            "missing='empty' to count them as empty."
        )
    if report.missing:
        action = "counted as empty" if missing == "empty" else "skipped with their GT"
        warnings.warn(
            f"{report.n_missing} labelled image(s) have no prediction file in {pred_dir} and are "
            f"{action}, e.g. {report.missing[0]}{PREDICTION_SUFFIX}.",
            stacklevel=2,
        )
    known = set(gt)
    report.unexpected = sorted(
        p.name[: -len(PREDICTION_SUFFIX)]
        for p in pred_dir.glob(f"*{PREDICTION_SUFFIX}")
        if p.name[: -len(PREDICTION_SUFFIX)] not in known
    )
    report.n_frames = len(frames)
    return frames, report
