"""DroneCrowd: official splits or the authors' 5 folds over clips, to frame records.

Layout::

    <root>/{train,val,test}_data/images/img<SSS><FFF>.jpg        SSS clip, FFF frame (1-based)
    <root>/{train,val,test}_data/ground_truth/GT_img<SSS><FFF>.mat

Folds (the authors' code): the clips of all three folders, sorted, shuffled by
``random.Random(42)``, dealt into 5 parts (``clips[i::5]``); fold k rotates the parts by k and
takes the first three for training, the fourth for validation and the fifth for testing.
Training may keep every n-th frame (the authors: n = 4) of the sorted training files.
"""

from __future__ import annotations

import random
import re
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

from dotloc.data.frames import FrameLabels, FrameRecord
from dotloc.data.labels import read_mat_points
from dotloc.data.split_dataset import ReadOptions, SplitDataset, check_every_nth, keep_frames
from dotloc.data.upcount import report_problems
from dotloc.errors import ConfigError, DataError

SPLITS = ("train", "val", "test")
N_FOLDS = 5
FOLD_SEED = 42

LAYOUT = """\
  <root>/{train,val,test}_data/images/img<SSS><FFF>.jpg       SSS clip, FFF frame
  <root>/{train,val,test}_data/ground_truth/GT_img<SSS><FFF>.mat"""

_NAME = re.compile(r"^img(\d{3})(\d{3})$")


def missing_root_message(root: Path) -> str:
    """What to tell a user whose DroneCrowd root (or one of its split folders) does not exist."""
    return (
        f"DroneCrowd not found at {root}. It is distributed by its authors at "
        f"github.com/VisDrone/DroneCrowd: download and unpack it so that the root holds\n{LAYOUT}\n"
        "then point data.root (or paths.data_dir) at it."
    )


def _folder_images(root: Path, folder: str) -> list[Path]:
    images = root / f"{folder}_data" / "images"
    if not images.is_dir():
        raise DataError(missing_root_message(root) + f"\n(missing folder: {images})")
    return sorted(images.glob("img*.jpg"))


def parse_stem(stem: str) -> tuple[str, int]:
    """(clip, frame) of a DroneCrowd image stem, e.g. ``img011042`` -> ("011", 42).

    Raises:
        ValueError: the stem is not ``img<SSS><FFF>``.
    """
    match = _NAME.match(stem)
    if match is None:
        raise ValueError(f"{stem!r} is not img<SSS><FFF>")
    return match.group(1), int(match.group(2))


def _select(files: list[Path], stem_of: Callable[[Path], str], split: str, fold: int) -> list[Path]:
    """The files of the authors' fold ``fold`` of ``split`` among those of all three folders;
    names off the pattern stay in, for the caller to report."""
    clips = sorted({_NAME.match(stem_of(p)).group(1) for p in files if _NAME.match(stem_of(p))})
    keep = set(fold_clips(clips, fold)[split])
    return [p for p in files if not _NAME.match(stem_of(p)) or stem_of(p)[3:6] in keep]


def _split_files(
    root: Path, split: str, fold: int | None, folder_files: Callable[[Path, str], list[Path]],
    stem_of: Callable[[Path], str],
) -> list[Path]:
    """The files (images or GT) of ``split``: its own folder, or the fold over all three."""
    if fold is None or fold == -1:
        return folder_files(root, split)
    every = [p for folder in SPLITS for p in folder_files(root, folder)]
    return _select(every, stem_of, split, fold)


def fold_clips(clips: list[str], fold: int) -> dict[str, list[str]]:
    """The authors' fold ``fold`` (0..4) of the sorted clip ids: {"train", "val", "test": clips}."""
    if not isinstance(fold, int) or not 0 <= fold < N_FOLDS:
        raise ConfigError(
            f"data.fold: got {fold!r}; use 0..{N_FOLDS - 1}, or null for the official split"
        )
    shuffled = sorted(clips)
    random.Random(FOLD_SEED).shuffle(shuffled)
    parts = deque(shuffled[i::N_FOLDS] for i in range(N_FOLDS))
    parts.rotate(fold)
    parts = list(parts)
    return {
        "train": [clip for part in parts[:-2] for clip in part],
        "val": parts[-2],
        "test": parts[-1],
    }


def dronecrowd_records(
    root: str | Path,
    split: str,
    fold: int | None = None,
    every_nth: int = 1,
    on_error: str = "raise",
) -> list[FrameRecord]:
    """The frames of one DroneCrowd split, sorted by path (clip, then frame).

    Args:
        root: the dataset folder.
        split: ``train``, ``val`` or ``test``.
        fold: None (or -1) for the official folders, else the authors' fold 0..4.
        every_nth: keep every n-th frame of the sorted list (the authors train on every 4th),
            of those the layout lists (as every reader keeps them: :func:`keep_frames`).
        on_error: ``raise`` for a file name off the pattern or a missing ``.mat`` file; ``skip``
            leaves such frames out with one warning naming them and their count.
    """
    root = Path(root)
    if split not in SPLITS:
        raise ConfigError(f"DroneCrowd split {split!r}: choose one of {SPLITS}")
    check_every_nth(every_nth)
    if not root.is_dir():
        raise DataError(missing_root_message(root))
    images = _split_files(root, split, fold, _folder_images, lambda p: p.stem)
    images = sorted(images, key=str)
    problems: list[str] = []
    records: list[FrameRecord] = []
    for image in images:
        match = _NAME.match(image.stem)
        if match is None:
            problems.append(f"{image}: DroneCrowd image names are img<SSS><FFF>.jpg (clip, frame)")
            continue
        labels = image.parent.parent / "ground_truth" / f"GT_{image.stem}.mat"
        if not labels.is_file():
            problems.append(f"ground-truth file {labels} of image {image} not found")
            continue
        records.append(FrameRecord(image, labels, match.group(1), 0, int(match.group(2))))
    report_problems(problems, on_error, f"DroneCrowd {split}")
    return keep_frames(records, every_nth)


class DroneCrowdDataset(SplitDataset):
    """One DroneCrowd split as raw samples (see :mod:`dotloc.data.frames`); altitude is nan.

    Args:
        root, split: as :func:`dronecrowd_records`.
        options: how to read it (:class:`~dotloc.data.split_dataset.ReadOptions`: ``fold`` and
            ``on_error`` as :func:`dronecrowd_records` takes them, ``every_nth`` (the authors
            train on every 4th frame), ``max_samples``, ``frame_size`` (DroneCrowd frames are
            1920 x 1080), ``on_size_mismatch``, ``issues``).
        fields: fields of ``options`` set by name (``fold=2``, ``every_nth=4``).
    """

    def __init__(
        self, root: str | Path, split: str, options: ReadOptions | None = None, **fields: Any
    ) -> None:
        read = ReadOptions.of(options, fields)
        records = dronecrowd_records(root, split, read.fold, on_error=read.on_error)
        super().__init__(records, read_mat_points, f"dronecrowd/{split}", read)


def _gt_files(root: Path, folder: str) -> list[Path]:
    gt_dir = root / f"{folder}_data" / "ground_truth"
    if not gt_dir.is_dir():
        raise DataError(missing_root_message(root) + f"\n(missing folder: {gt_dir})")
    return sorted(gt_dir.glob("GT_img*.mat"))


def dronecrowd_labels(root: str | Path, split: str, fold: int | None = None) -> list[FrameLabels]:
    """The labels-only mode of :func:`dronecrowd_records`: the split's ``GT_img*.mat`` files
    (official folder or the authors' fold), read as written, without looking at the images.

    Raises:
        DataError: a folder is missing, a file is off the pattern or unreadable, or the split
            holds no ground-truth file (the message names it).
    """
    root = Path(root)
    if not root.is_dir():
        raise DataError(missing_root_message(root))
    fold = None if fold is None else int(fold)
    files = _split_files(root, split, fold, _gt_files, lambda p: p.stem[3:])
    frames: list[FrameLabels] = []
    for path in files:
        match = _NAME.match(path.stem[3:])
        if match is None:
            raise DataError(
                f"{path}: DroneCrowd ground-truth files are named GT_img<SSS><FFF>.mat "
                "(clip, frame)."
            )
        frames.append(
            FrameLabels(path.stem[3:], match.group(1), int(match.group(2)), read_mat_points(path))
        )
    if not frames:
        raise DataError(
            f"No GT_img*.mat files for the {split} split under {root}; nothing to evaluate."
        )
    return frames
