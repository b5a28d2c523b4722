"""UP-COUNT (and the synthetic set, which is written in its layout): split files to frame records.

Layout::

    <root>/train.txt, val.txt, test.txt                     one sequence folder name per line
    <root>/images/<seq>/<seq>__<frame>__<altitude>.jpg
    <root>/labels/<seq>/<seq>__<frame>__<altitude>.txt      one "x y" row per head (may be empty)
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from dotloc.data.frames import FrameLabels, FrameRecord, number_sequences
from dotloc.data.images import IMAGE_SUFFIXES
from dotloc.data.issues import warn
from dotloc.data.labels import parse_number, read_points
from dotloc.data.split_dataset import ReadOptions, SplitDataset
from dotloc.errors import ConfigError, DataError

SPLITS = ("train", "val", "test")
# Splits a root may hold besides the three: the synthetic set's held-out-style test split.
EXTRA_SPLITS = ("test_held_out",)

LAYOUT = """\
  <root>/train.txt, val.txt, test.txt                 one sequence folder name per line
  <root>/images/<seq>/<seq>__<frame>__<altitude>.jpg
  <root>/labels/<seq>/<seq>__<frame>__<altitude>.txt  one "x y" row per head"""

WHERE = (
    "UP-COUNT is published on Zenodo (doi 10.5281/zenodo.12683104; project page up-count.github.io)"
)


def missing_root_message(root: Path) -> str:
    """What to tell a user whose UP-COUNT root does not exist."""
    return (
        f"UP-COUNT not found at {root}. {WHERE}: download and unpack it so that the root holds\n"
        f"{LAYOUT}\nthen point data.root (or paths.data_dir) at it."
    )


def split_stem(stem: str) -> tuple[str, int, float]:
    """``<seq>__<frame>__<altitude>`` -> (sequence, frame, altitude in metres).

    Raises:
        ValueError: the stem does not follow the pattern (numbers are read strictly:
            ``int()`` and ``float()`` would also take ``1_2``, ``nan`` and non-ASCII digits).
    """
    parts = stem.split("__")
    if len(parts) != 3 or not (parts[1].isascii() and parts[1].isdigit()):
        raise ValueError(f"{stem!r} is not <seq>__<frame>__<altitude>")
    return parts[0], int(parts[1]), parse_number(parts[2])


def parse_stem(stem: str) -> tuple[str, int]:
    """(sequence, frame) of an UP-COUNT image stem, e.g. ``0007__0012__61.5`` -> ("0007", 12).

    Raises:
        ValueError: the stem does not follow the pattern.
    """
    sequence, frame, _ = split_stem(stem)
    return sequence, frame


def parse_name(path: Path) -> tuple[str, int, float]:
    """``<seq>__<frame>__<altitude>`` -> (sequence, frame, altitude in metres).

    Raises:
        DataError: the name does not follow the pattern, naming the file.
    """
    try:
        return split_stem(path.stem)
    except ValueError:
        raise DataError(
            f"{path}: UP-COUNT image names are <seq>__<frame>__<altitude>{path.suffix} "
            "(e.g. 0007__0012__61.5.jpg), with the altitude in metres"
        ) from None


def split_sequences(split_file: Path) -> list[tuple[int, str]]:
    """(line number, sequence) of each sequence a split file lists, blank lines and repeats
    left out; both modes of the reader (images and labels-only) read the split files here."""
    pairs: list[tuple[int, str]] = []
    seen: set[str] = set()
    for number, line in enumerate(split_file.read_text(encoding="utf-8-sig").splitlines(), start=1):
        sequence = line.strip()
        if sequence and sequence not in seen:
            seen.add(sequence)
            pairs.append((number, sequence))
    return pairs


def upcount_records(root: str | Path, split: str, on_error: str = "raise") -> list[FrameRecord]:
    """The frames of one UP-COUNT split, sorted by sequence and frame.

    Args:
        root: the dataset folder.
        split: ``train``, ``val`` or ``test``.
        on_error: ``raise`` a DataError for a split sequence without folder, a sequence without
            images, or a frame without label file; ``skip`` leaves them out with one warning
            naming them and their count.
    """
    root = Path(root)
    if split not in SPLITS + EXTRA_SPLITS:
        raise ConfigError(f"UP-COUNT split {split!r}: choose one of {SPLITS + EXTRA_SPLITS}")
    if not root.is_dir():
        raise DataError(missing_root_message(root))
    split_file = root / f"{split}.txt"
    if not split_file.is_file():
        raise DataError(
            f"UP-COUNT split file {split_file} not found. {WHERE}; its root holds\n{LAYOUT}"
        )
    problems: list[str] = []
    records: list[FrameRecord] = []
    for number, sequence in split_sequences(split_file):
        folder = root / "images" / sequence
        if not folder.is_dir():
            problems.append(
                f"{split_file}, line {number}: sequence {sequence!r} has no folder {folder}"
            )
            continue
        images = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)
        if not images:
            problems.append(
                f"{split_file}, line {number}: sequence folder {folder} holds no images"
            )
            continue
        for image in images:
            try:
                _, frame, altitude = parse_name(image)
            except DataError as error:
                problems.append(str(error))
                continue
            labels = root / "labels" / sequence / f"{image.stem}.txt"
            if not labels.is_file():
                problems.append(f"label file {labels} of image {image} not found")
                continue
            records.append(FrameRecord(image, labels, sequence, 0, frame, altitude))
    report_problems(problems, on_error, f"UP-COUNT {split}")
    records.sort(key=lambda r: (r.sequence, r.frame, r.stem))
    return number_sequences(records)


def upcount_labels(root: str | Path, split: str, name: str = "upcount") -> list[FrameLabels]:
    """The labels-only mode of :func:`upcount_records`: every label file of the split's
    sequences (``labels/<seq>/*.txt``), read as written, without looking at the images.

    Args:
        root: the dataset folder (it must exist: the caller names the dataset when it does not).
        split: ``train``, ``val``, ``test`` (or ``test_held_out``).
        name: the dataset, for messages (``synthetic`` is read here too).

    Raises:
        DataError: the split file, a sequence's label folder or a label file is missing or
            malformed, or the split lists no sequences (the message names it).
    """
    root = Path(root)
    split_file = root / f"{split}.txt"
    if not split_file.is_file():
        raise DataError(
            f"Split file {split_file} not found; an {name} root holds train.txt, val.txt and "
            f"test.txt (one sequence per line) and labels/<seq>/<stem>.txt."
        )
    frames: list[FrameLabels] = []
    for number, sequence in split_sequences(split_file):
        folder = root / "labels" / sequence
        if not folder.is_dir():
            raise DataError(
                f"{split_file}, line {number}: sequence {sequence!r} has no label folder {folder}."
            )
        files = label_files(folder)
        if not files:
            raise DataError(
                f"{split_file}, line {number}: label folder {folder} holds no .txt label files."
            )
        for path in files:
            _, frame, _ = parse_name(path)
            frames.append(FrameLabels(path.stem, sequence, frame, read_points(path)))
    if not frames:
        raise DataError(f"{split_file} lists no sequences; nothing to evaluate.")
    return frames


def label_files(folder: Path) -> list[Path]:
    """The label files of one sequence's folder ``labels/<seq>/``, sorted by name."""
    return sorted(folder.glob("*.txt"))


def read_label_tree(
    labels_dir: str | Path, sequences: Iterable[str] | None = None
) -> dict[str, np.ndarray]:
    """Ground truth of a label tree ``<labels_dir>/<seq>/<stem>.txt`` as stem -> points, each
    file read by :func:`~dotloc.data.labels.read_points` as the readers above read it.

    ``sequences``: the sequence folders to read (default: every folder, sorted).

    Raises:
        DataError: ``labels_dir`` or a sequence's folder is missing, or a label file is
            malformed (the message names it).
    """
    labels_dir = Path(labels_dir)
    if not labels_dir.is_dir():
        raise DataError(f"{labels_dir}: label directory not found.")
    folders = (
        [labels_dir / s for s in sequences]
        if sequences is not None
        else sorted(p for p in labels_dir.iterdir() if p.is_dir())
    )
    out: dict[str, np.ndarray] = {}
    for folder in folders:
        if not folder.is_dir():
            raise DataError(f"{folder}: sequence label folder not found.")
        out.update((path.stem, read_points(path)) for path in label_files(folder))
    return out


def report_problems(problems: list[str], on_error: str, what: str) -> None:
    """Raise on the first problem (``on_error=raise``) or warn once with all of them (``skip``)."""
    if not problems:
        return
    if on_error != "skip":
        more = f" (and {len(problems) - 1} more problem(s))" if len(problems) > 1 else ""
        raise DataError(
            f"{problems[0]}{more}. Fix the dataset, or set data.on_error=skip to leave such "
            "entries out with a warning"
        )
    listed = "\n  ".join(problems[:20]) + ("\n  ..." if len(problems) > 20 else "")
    warn(
        f"{what}: {len(problems)} problem(s), the frames concerned left out (on_error=skip):\n  {listed}"
    )


class UpCountDataset(SplitDataset):
    """One UP-COUNT split as raw samples (see :mod:`dotloc.data.frames`); altitude from names.

    Args:
        root, split: as :func:`upcount_records`.
        options: how to read it (:class:`~dotloc.data.split_dataset.ReadOptions`: ``on_error``
            as :func:`upcount_records` takes it, ``every_nth``, ``max_samples``, ``frame_size``
            (UP-COUNT frames are 3840 x 2160), ``on_size_mismatch``, ``issues``).
        name: dataset name for messages (``synthetic`` reads this layout too).
        fields: fields of ``options`` set by name (``every_nth=3``, ``on_error="skip"``).
    """

    def __init__(
        self,
        root: str | Path,
        split: str,
        options: ReadOptions | None = None,
        *,
        name: str = "upcount",
        **fields: Any,
    ) -> None:
        read = ReadOptions.of(options, fields)
        records = upcount_records(root, split, read.on_error)
        super().__init__(records, read_points, f"{name}/{split}", read)
