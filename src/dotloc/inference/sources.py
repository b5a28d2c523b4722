"""What ``src/predict.py`` is pointed at: an image, a folder, a glob pattern or a video file.

:func:`resolve_input` tells them apart and lists the images (sorted, as
:func:`dotloc.data.folder.find_images` finds them). Each image gets a *name*, its path
relative to the input's root in POSIX form (the key of ``points.csv`` / ``points.json``), and an
*output stem*, the path without suffix that its ``loc/<stem>_loc.txt`` and ``overlays/<stem>.jpg``
are named after: the bare file stem when all stems are distinct (the evaluation toolkit's flat
layout), else the relative path, so that ``a/0001.jpg`` and ``b/0001.jpg`` never overwrite
each other.
"""

from __future__ import annotations

import glob
import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from dotloc.data.folder import find_images
from dotloc.data.images import IMAGE_SUFFIXES
from dotloc.errors import DataError

VIDEO_SUFFIXES = (".mp4", ".mov", ".avi", ".mkv")
_GLOB_CHARS = set("*?[")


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
    """File stems when they are all distinct, else relative paths without suffix."""
    stems = [p.stem for p in files]
    if len(set(stems)) == len(stems):
        return stems
    return [_relative(p, root).with_suffix("").as_posix() for p in files]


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
        return InputSource("images", text, tuple(files), path)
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
    return InputSource("images", text, tuple(files), common_root(files))


def common_root(files: list[Path]) -> Path:
    parents = [str(p.resolve().parent) for p in files]
    return Path(os.path.commonpath(parents)) if parents else Path(".")
