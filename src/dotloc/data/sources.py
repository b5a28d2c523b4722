"""What ``src/predict.py`` and ``src/track.py`` are pointed at: an image, a folder, a glob
pattern or a video file (``src/track.py`` reads MOTChallenge sequence folders first).

:func:`resolve_input` tells them apart and lists the images (sorted, as
:func:`dotloc.data.folder.find_images` finds them). Each image gets a *name*, its path
relative to the input's root in POSIX form (the key of ``points.csv`` / ``points.json``), and an
*output stem*, the path without suffix that its ``loc/<stem>_loc.txt`` and ``overlays/<stem>.jpg``
are named after: the bare file stem when all stems are distinct (the evaluation toolkit's flat
layout), else the relative path, so that ``a/0001.jpg`` and ``b/0001.jpg`` never overwrite
each other, and the relative path with its suffix when even those repeat (``a.jpg`` and
``a.png``: ``loc/a.jpg_loc.txt``, ``loc/a.png_loc.txt``). Stems are compared ignoring case,
as a case-insensitive disk (macOS, Windows) would; two files whose names differ only in case
are refused.

A folder or pattern never yields the outputs of an earlier predict run: a folder holding a
predict ``counts.csv`` is such a run's output folder, and its ``overlays/`` and
``density.png`` are left out, with a warning saying how many.
"""

from __future__ import annotations

import glob
import logging
import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from dotloc.data.folder import find_images
from dotloc.data.images import IMAGE_SUFFIXES
from dotloc.errors import DataError
from dotloc.video.video_io import VIDEO_SUFFIXES  # the one list, shared with src/track.py

_GLOB_CHARS = set("*?[")
#: The first line of a predict run's counts.csv: what marks a folder as one's outputs.
COUNTS_HEADER = "image,count"
#: What a predict run writes that could be read back as input images.
OUTPUT_IMAGES = ("overlays", "density.png")

log = logging.getLogger("dotloc.predict")


@dataclass(frozen=True)
class InputSource:
    """A resolved input: ``kind`` ``"images"`` (``files`` sorted) or ``"video"`` (one file).

    ``root`` is the folder that image names are relative to.
    """

    kind: Literal["images", "video"]
    source: str
    files: tuple[Path, ...]
    root: Path

    @property
    def names(self) -> list[str]:
        """Per image, its path relative to ``root`` (POSIX), the key of the point files."""
        return [_relative(p, self.root).as_posix() for p in self.files]

    @property
    def output_stems(self) -> list[str]:
        """Per image, the stem its ``_loc.txt`` and overlay are named after (see module docs)."""
        return output_stems(self.files, self.root)


def _relative(path: Path, root: Path) -> Path:
    try:
        return path.resolve().relative_to(root.resolve())
    except ValueError:
        return Path(path.name)


def output_stems(files: tuple[Path, ...] | list[Path], root: Path) -> list[str]:
    """Output stems of ``files`` (see the module docs): unique also on a case-insensitive disk.

    Raises:
        DataError: a file is listed twice, or two names differ only in upper / lower case.
    """
    seen: dict[Path, Path] = {}
    for path in files:
        key = path.resolve()
        if key in seen:
            raise DataError(
                f"image {path} is listed twice (also as {seen[key]}); its outputs would be "
                f"written twice. Give each image once."
            )
        seen[key] = path
    relative = [_relative(p, root) for p in files]
    candidates = (
        [p.stem for p in files],
        [r.with_suffix("").as_posix() for r in relative],
        [r.as_posix() for r in relative],
    )
    for stems in candidates:
        if len({s.casefold() for s in stems}) == len(stems):
            return stems
    first: dict[str, Path] = {}
    for path, stem in zip(files, candidates[-1]):
        if stem.casefold() in first:
            raise DataError(
                f"images {first[stem.casefold()]} and {path} have names that differ only in "
                f"upper / lower case: their outputs would overwrite each other on a "
                f"case-insensitive disk (macOS, Windows); rename one."
            )
        first[stem.casefold()] = path
    raise AssertionError("unreachable: the names are distinct")


def duplicate_stems(files: tuple[Path, ...] | list[Path]) -> list[str]:
    """Stems shared by more than one of ``files`` (sorted)."""
    return sorted(s for s, n in Counter(p.stem for p in files).items() if n > 1)


def _kind_of_file(path: Path) -> Literal["images", "video"]:
    suffix = path.suffix.lower()
    if suffix in VIDEO_SUFFIXES:
        return "video"
    if suffix in IMAGE_SUFFIXES:
        return "images"
    raise DataError(
        f"input {path}: unsupported file extension {path.suffix!r}; give an image "
        f"({', '.join(IMAGE_SUFFIXES)}), a video ({', '.join(VIDEO_SUFFIXES)}), a folder of "
        f"images or a glob pattern such as 'frames/*.jpg'."
    )


def resolve_input(source: str | os.PathLike) -> InputSource:
    """An :class:`InputSource` for an image file, a video file, a folder or a glob pattern.

    Raises:
        DataError: the path does not exist, has an unsupported extension, or no image is
            found (an empty folder, a pattern matching nothing or only videos).
    """
    text = str(source)
    path = Path(text).expanduser()
    if path.is_file():
        kind = _kind_of_file(path)
        return InputSource(kind, text, (path,), path.parent)
    if path.is_dir():
        videos = sorted(p for p in path.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
        if videos and not any(p.suffix.lower() in IMAGE_SUFFIXES for p in path.rglob("*")):
            raise DataError(
                f"input folder {path} holds video(s) (e.g. {videos[0].name}) and no images; "
                f"predict one video at a time: input={videos[0]}"
            )
        files = find_images(path)  # raises DataError naming the folder when it has no images
        return InputSource("images", text, tuple(without_outputs(files, path, text)), path)
    if not _GLOB_CHARS & set(text):
        raise DataError(
            f"input {text!r} does not exist: give an image, a video, a folder of images or a "
            f"glob pattern such as 'frames/*.jpg'."
        )
    matches = [Path(p) for p in glob.glob(str(path), recursive=True)]
    videos = sorted(p for p in matches if p.is_file() and p.suffix.lower() in VIDEO_SUFFIXES)
    images = [p for p in matches if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES]
    if not images and videos:
        raise DataError(
            f"input {text!r} matches {len(videos)} video(s) (e.g. {videos[0]}) and no images; "
            f"predict one video at a time: input={videos[0]}"
        )
    files = find_images(text)  # raises DataError naming the pattern when nothing matches
    root = common_root(files)
    return InputSource("images", text, tuple(without_outputs(files, root, text)), root)


def is_predict_output(folder: Path) -> bool:
    """Whether ``folder`` holds the outputs of a predict run (a counts.csv it wrote)."""
    counts = folder / "counts.csv"
    try:
        with counts.open(encoding="utf-8", errors="replace") as handle:
            return handle.readline().strip() == COUNTS_HEADER
    except OSError:
        return False


def without_outputs(files: list[Path], root: Path, source: str) -> list[Path]:
    """``files`` less the images that predict runs wrote in output folders at or below
    ``root`` (their ``overlays/`` and ``density.png``); warns with a count per folder.

    Raises:
        DataError: nothing but such outputs is left.
    """
    root = root.resolve()
    verdict: dict[Path, bool] = {}

    def output_folder(path: Path) -> Path | None:
        """The predict output folder that wrote ``path``, if any."""
        for folder in path.parents:
            if folder != root and root not in folder.parents:
                return None
            inner = path.relative_to(folder).parts
            if inner[0] in OUTPUT_IMAGES and (inner[0] == "overlays" or len(inner) == 1):
                if folder not in verdict:
                    verdict[folder] = is_predict_output(folder)
                if verdict[folder]:
                    return folder
        return None

    kept: list[Path] = []
    left_out: Counter[Path] = Counter()
    for path in files:
        folder = output_folder(path.resolve())
        if folder is None:
            kept.append(path)
        else:
            left_out[folder] += 1
    for folder, n in sorted(left_out.items()):
        log.warning(
            "input %s: left out %d image(s) in %s (overlays/, density.png): the outputs of an "
            "earlier predict run (out=%s), not input images",
            source,
            n,
            folder,
            folder,
        )
    if not kept:
        folder = next(iter(sorted(left_out)))
        raise DataError(
            f"input {source!r} holds only the outputs of earlier predict runs (e.g. the overlays "
            f"in {folder}); give the folder of the original images. To predict on an overlay "
            f"anyway, give its folder or file itself: input={folder / 'overlays'}"
        )
    return kept


def common_root(files: list[Path]) -> Path:
    parents = [str(p.resolve().parent) for p in files]
    return Path(os.path.commonpath(parents)) if parents else Path(".")
