"""Unlabelled images for prediction: a folder, a glob pattern, or a single file."""

from __future__ import annotations

import glob
import math
from pathlib import Path
from typing import Any

import numpy as np
from torch.utils.data import Dataset

from dotloc.data.images import IMAGE_SUFFIXES, read_image
from dotloc.errors import DataError


def find_images(source: str | Path) -> list[Path]:
    """Image files of a folder (recursively), a glob pattern, or one file; sorted.

    Raises:
        DataError: nothing matches, naming the source and the accepted suffixes.
    """
    text = str(source)
    path = Path(text).expanduser()
    if path.is_dir():
        files = [p for p in path.rglob("*") if p.suffix.lower() in IMAGE_SUFFIXES]
    elif path.is_file():
        files = [path]
    else:
        files = [Path(p) for p in glob.glob(str(path), recursive=True)]
        files = [p for p in files if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES]
    if not files:
        raise DataError(
            f"no images found at {text!r}: give a folder, a glob pattern (e.g. 'frames/*.jpg') "
            f"or a file, with suffixes {', '.join(IMAGE_SUFFIXES)}"
        )
    return sorted(files)


class ImageFolderDataset(Dataset):
    """Raw samples (see :mod:`dotloc.data.frames`) of unlabelled images, any size, any format.

    ``points`` is empty, ``altitude`` nan, ``sequence`` the parent folder's name,
    ``sequence_id`` its index among the sorted folder names, ``frame`` the position in the sorted
    file list.
    """

    def __init__(self, source: str | Path, max_samples: int | None = None) -> None:
        self.files = find_images(source)
        if max_samples is not None:
            self.files = self.files[: int(max_samples)]
        self.sequences = sorted({p.parent.name for p in self.files})
        self._sequence_ids = {name: i for i, name in enumerate(self.sequences)}
        self.name = f"predict:{source}"

    def __len__(self) -> int:
        return len(self.files)

    def __getitem__(self, index: int) -> dict[str, Any]:
        path = self.files[index]
        image = read_image(path)
        return {
            "image": image,
            "points": np.zeros((0, 2), dtype=np.float32),
            "altitude": math.nan,
            "sequence": path.parent.name,
            "sequence_id": self._sequence_ids[path.parent.name],
            "frame": index,
            "stem": path.stem,
            "orig_size": (image.shape[1], image.shape[0]),
            "scale": (1.0, 1.0),
            "index": index,
            "path": str(path),
        }
