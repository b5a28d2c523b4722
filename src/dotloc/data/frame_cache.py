"""A cache of decoded frames on disk: each image decoded once, then read back as an array.

``data.cache=uint8`` keeps every frame the readers decode as a ``.npy`` file (H x W x 3 uint8)
under ``data.cache_dir``; later reads map it (``np.load(mmap_mode="r")``, served from the page
cache once read) instead of decoding the JPEG again. Meant for small sets read every epoch: a
3840 x 2160 frame is 24.9 MB in the cache against ~4 MB as a JPEG.

An entry is named by the image's absolute path, modification time and size, so an image that
changed is decoded again (under a new name; the stale entry is left for the user to delete with
the folder). Free space is checked before each write: when the cache's disk would keep less
than ``reserve_bytes`` free, the frame is not cached (a warning says so once) and training goes
on with decoding.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np

from dotloc.data.issues import warn
from dotloc.diskspace import format_bytes, free_bytes
from dotloc.errors import ConfigError

CACHE_MODES = ("none", "uint8")
DEFAULT_RESERVE = 2 * 2**30  # bytes the cache leaves free on its disk


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/dotloc/frames`` (``~/.cache/dotloc/frames``)."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "dotloc" / "frames"


class FrameCache:
    """Decoded frames under ``folder``, one ``.npy`` file each.

    Args:
        folder: where the entries are written (made when needed).
        reserve_bytes: free space the cache leaves on its disk.
    """

    def __init__(self, folder: str | os.PathLike, reserve_bytes: int = DEFAULT_RESERVE) -> None:
        self.folder = Path(folder)
        self.reserve_bytes = int(reserve_bytes)
        self._warned = False

    def entry(self, path: str | os.PathLike) -> Path:
        """The cache file of image ``path`` as it is now (path, mtime and size)."""
        image = Path(path).absolute()
        stat = image.stat()
        key = hashlib.sha256(f"{image}\0{stat.st_mtime_ns}\0{stat.st_size}".encode()).hexdigest()
        return self.folder / f"{key[:40]}.npy"

    def read(self, path: str | os.PathLike, decode: Callable[[Path], np.ndarray]) -> np.ndarray:
        """Image ``path``: from its cache entry, or ``decode(path)`` and written to one."""
        entry = self.entry(path)
        try:
            return np.array(np.load(entry, mmap_mode="r"))
        except FileNotFoundError:
            pass
        except (ValueError, OSError):  # a torn or foreign file: decode and write it again
            pass
        image = decode(Path(path))
        self._write(entry, image)
        return image

    def _write(self, entry: Path, image: np.ndarray) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        free = free_bytes(self.folder)
        if free is not None and free - image.nbytes < self.reserve_bytes:
            if not self._warned:
                warn(
                    f"data.cache=uint8: {self.folder} has {format_bytes(free)} free, less than "
                    f"{format_bytes(image.nbytes + self.reserve_bytes)} needed to cache a "
                    "frame and keep the reserve; frames are decoded without caching. Free space "
                    "there or set data.cache_dir to another disk."
                )
                self._warned = True
            return
        partial = entry.with_name(f"{entry.stem}.{os.getpid()}.partial")
        with open(partial, "wb") as handle:
            np.save(handle, np.ascontiguousarray(image))
        os.replace(partial, entry)  # readers never see half an entry


def frame_cache(mode: str, folder: str | os.PathLike | None) -> FrameCache | None:
    """The cache of ``data.cache=mode`` (None for ``none``) under ``folder`` (None: the default)."""
    if mode not in CACHE_MODES:
        raise ConfigError(f"data.cache: got {mode!r}; choose one of {list(CACHE_MODES)}")
    if mode == "none":
        return None
    return FrameCache(default_cache_dir() if folder is None else folder)
