"""Reading and writing video files with OpenCV."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np

from dotloc.errors import ConfigError, DataError

#: The video file suffixes every program accepts (predict, track).
VIDEO_SUFFIXES = (".mp4", ".mov", ".avi", ".mkv")


def video_fps(path: str | Path) -> float:
    """Frame rate stored in a video file (0 when the container does not say)."""
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise DataError(f"Video {path} cannot be opened (missing file or unsupported codec).")
    try:
        return float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    finally:
        cap.release()


def iter_frames(path: str | Path, every: int = 1) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(frame_index, BGR frame)`` for every ``every``-th frame of a video file."""
    if every < 1:
        raise ConfigError(f"every must be >= 1; got {every}.")
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise DataError(f"Video {path} cannot be opened (missing file or unsupported codec).")
    try:
        index = 0
        while True:
            ok, frame = cap.read()
            if not ok:
                return
            if index % every == 0:
                yield index, frame
            index += 1
    finally:
        cap.release()


class VideoWriter:
    """An ``mp4v`` video writer opened lazily on the first frame (which fixes the size)."""

    def __init__(self, path: str | Path, fps: float, fourcc: str = "mp4v") -> None:
        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise ConfigError(f"Video fps must be a positive number; got {fps}.")
        self.path = Path(path)
        self.fps = float(fps)
        self.fourcc = fourcc
        self.frames = 0
        self._writer: cv2.VideoWriter | None = None
        self._size: tuple[int, int] | None = None

    def write(self, frame: np.ndarray) -> None:
        """Append a BGR uint8 frame; every frame must have the first one's size."""
        h, w = frame.shape[:2]
        if self._writer is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._writer = cv2.VideoWriter(
                str(self.path), cv2.VideoWriter_fourcc(*self.fourcc), self.fps, (w, h)
            )
            if not self._writer.isOpened():
                raise ConfigError(
                    f"OpenCV cannot write {self.path} with codec {self.fourcc!r}; "
                    "try another codec or a .avi file."
                )
            self._size = (w, h)
        elif (w, h) != self._size:
            raise DataError(
                f"Frame {self.frames} is {w}x{h}, the video {self.path} is "
                f"{self._size[0]}x{self._size[1]}."
            )
        self._writer.write(frame)
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        if self._writer is not None:
            self._writer.release()
            self._writer = None

    def __enter__(self) -> VideoWriter:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
