"""The reader shared by every dataset layout: one record per frame in, one raw sample out.

A raw sample is a dict:

- ``image``: H x W x 3 uint8 RGB; ``points``: (N, 2) float32 x, y in its pixels, clipped to it;
- ``label_points``: the label file's points as written (original frame pixels, not clipped:
  the evaluation toolkit scores against these);
- ``altitude``: metres (nan when unknown); ``sequence`` (name), ``sequence_id`` (index of the
  sequence in the split's sorted sequence list), ``frame`` (int), ``stem`` (file stem);
- ``orig_size``: (w, h) of the file; ``scale``: original pixels per ``image`` pixel in x and y
  ((1, 1) unless the frame was resized to ``frame_size``); ``index``: position in the dataset;
  ``path``: the image file, for messages.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from torch.utils.data import Dataset

from dotloc.data.images import read_image
from dotloc.data.issues import IssueLog, warn
from dotloc.data.labels import clip_points
from dotloc.errors import ConfigError, DataError

SIZE_MISMATCH = ("raise", "resize", "pad")
FAR_OUTSIDE_PX = 2.0  # datasets.md: points may fall outside the frame "by a pixel or two"


@dataclass(frozen=True)
class FrameRecord:
    """Where one frame and its labels live, and what its name says about it.

    ``labels`` is the frame's label file; a layout that keeps all labels in one file (the
    folder + CSV dataset) gives the frame's ``points`` instead (None: read ``labels``).
    """

    image: Path
    labels: Path | None
    sequence: str
    sequence_id: int
    frame: int
    altitude: float = math.nan
    points: np.ndarray | None = field(default=None, compare=False, repr=False)

    @property
    def stem(self) -> str:
        """The image file's name without its suffix."""
        return self.image.stem


@dataclass(frozen=True)
class FrameLabels:
    """One labelled frame without its image (the readers' labels-only mode, for evaluation):
    the image stem, what the layout says about it, and its points as labelled (not clipped)."""

    stem: str
    sequence: str
    frame: int
    points: np.ndarray = field(compare=False, repr=False)


def number_sequences(records: Sequence[FrameRecord]) -> list[FrameRecord]:
    """Give each record the index of its sequence in the sorted list of the records' sequences."""
    ids = {name: i for i, name in enumerate(sorted({r.sequence for r in records}))}
    return [replace(r, sequence_id=ids[r.sequence]) for r in records]


class FrameDataset(Dataset):
    """Frames of one split: reads image and labels, checks the size, clips the points.

    Args:
        records: the split's frames, in order.
        read_labels: label file -> (N, 2) points (raises DataError naming file and line).
        name: for messages, e.g. ``"upcount/train"``.
        frame_size: expected (w, h) of every frame; None accepts any size.
        on_size_mismatch: for a frame of another size: ``raise`` a DataError, ``resize`` it (and
            its points) to ``frame_size``, or ``pad`` it with black at the right and bottom.
        issues: where clipped points are counted (a fresh log when None).
    """

    def __init__(
        self,
        records: Sequence[FrameRecord],
        read_labels: Callable[[Path], np.ndarray],
        name: str,
        frame_size: Sequence[int] | None = None,
        on_size_mismatch: str = "raise",
        issues: IssueLog | None = None,
    ) -> None:
        if on_size_mismatch not in SIZE_MISMATCH:
            raise ConfigError(
                f"data.on_size_mismatch: got {on_size_mismatch!r}; choose one of {SIZE_MISMATCH}"
            )
        self.records = list(records)
        self.read_labels = read_labels
        self.name = name
        self.frame_size = None if frame_size is None else (int(frame_size[0]), int(frame_size[1]))
        self.on_size_mismatch = on_size_mismatch
        self.issues = issues if issues is not None else IssueLog(name)
        self.sequences = sorted({r.sequence for r in self.records})
        #: decoded frames on disk (:mod:`dotloc.data.frame_cache`); the data module sets it
        self.cache = None

    def __len__(self) -> int:
        return len(self.records)

    def __getitem__(self, index: int) -> dict[str, Any]:
        record = self.records[index]
        if self.cache is None:
            image = read_image(record.image)
        else:
            image = self.cache.read(record.image, read_image)
        labels, points = self._points(record, image.shape[1], image.shape[0])
        height, width = image.shape[:2]
        image, points, scale = self._fit_frame(image, points, record.image)
        return {
            "image": image,
            "points": points,
            "label_points": labels,
            "altitude": float(record.altitude),
            "sequence": record.sequence,
            "sequence_id": record.sequence_id,
            "frame": record.frame,
            "stem": record.stem,
            "orig_size": (width, height),
            "scale": scale,
            "index": index,
            "path": str(record.image),
        }

    def _points(self, record: FrameRecord, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
        """The label file's points as written, and clipped to the frame."""
        if record.points is not None:
            labels = np.asarray(record.points, dtype=np.float32).reshape(-1, 2)
        elif record.labels is None:
            empty = np.zeros((0, 2), dtype=np.float32)
            return empty, empty
        else:
            labels = self.read_labels(record.labels)
        points, outside, farthest = clip_points(labels, width, height)
        if outside:
            self.issues.add("clipped_points", outside)
            self.issues.add("clipped_files")
            if farthest > FAR_OUTSIDE_PX and self.issues.first("far_outside_warned"):
                where = record.labels if record.labels is not None else f"points of {record.image}"
                warn(
                    f"{where}: {outside} point(s) lie outside the {width}x{height} frame, "
                    f"up to {farthest:.1f} px (more than the usual pixel or two): are the labels "
                    "for this image? They were clipped to the frame; further clipping is only "
                    "counted and reported at the end"
                )
        return labels, points

    def _fit_frame(
        self, image: np.ndarray, points: np.ndarray, path: Path
    ) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
        height, width = image.shape[:2]
        if self.frame_size is None or (width, height) == self.frame_size:
            return image, points, (1.0, 1.0)
        frame_w, frame_h = self.frame_size
        if self.on_size_mismatch == "resize":
            image = cv2.resize(image, (frame_w, frame_h), interpolation=cv2.INTER_AREA)
            factor = np.array([frame_w / width, frame_h / height], dtype=np.float32)
            return image, points * factor, (width / frame_w, height / frame_h)
        if self.on_size_mismatch == "pad" and width <= frame_w and height <= frame_h:
            padded = np.zeros((frame_h, frame_w, 3), dtype=np.uint8)
            padded[:height, :width] = image
            return padded, points, (1.0, 1.0)
        hint = (
            "on_size_mismatch=resize"
            if self.on_size_mismatch == "pad"
            else ("on_size_mismatch=resize or pad")
        )
        raise DataError(
            f"{path}: image is {width}x{height}, expected {frame_w}x{frame_h} (data.frame_size of "
            f"{self.name}); set data.{hint} to accept such frames, or data.frame_size=null"
        )
