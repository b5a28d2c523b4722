"""Inputs of ``src/track.py`` as sequences of frames, and the detect-and-track loop.

:func:`open_sequences` turns ``src/track.py``'s ``input`` into sequences of frames: a video
file, frames (a folder sorted by name, a glob pattern, an image), a MOTChallenge sequence
folder (``img1/`` + ``seqinfo.ini``, e.g. a synthetic flight or an UP-COUNT-TRACK sequence) or
a folder of such sequences. Everything but the MOTChallenge layout is resolved by
:func:`dotloc.data.sources.resolve_input`, the resolver ``src/predict.py`` uses, with its suffix
lists (:data:`dotloc.data.images.IMAGE_SUFFIXES`, :data:`dotloc.video.video_io.VIDEO_SUFFIXES`)
and messages; ``seqinfo.ini`` is read by :mod:`dotloc.tracking.mot`.

:func:`track_sequence` runs detection and tracking frame by frame. With a
:class:`~dotloc.tracking.video_counter.VideoCounter` (the per-frame loop of both
``src/predict.py`` on a video and ``src/track.py``: track, count at the line, map, draw) its
video outputs are written too. Either way the tracker's rows are collected by a
:class:`~dotloc.tracking.track_log.TrackLog`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from dotloc.data.images import IMAGE_SUFFIXES
from dotloc.data.sources import resolve_input
from dotloc.errors import DataError
from dotloc.tracking.camera_motion import IDENTITY
from dotloc.tracking.mot import TrackSet, read_gt_sequence, read_seqinfo_fields, seqinfo_number
from dotloc.tracking.track_log import TrackLog
from dotloc.video.video_io import VIDEO_SUFFIXES, iter_frames, video_fps

__all__ = [
    "IMAGE_SUFFIXES",
    "VIDEO_SUFFIXES",
    "Sequence",
    "TrackRun",
    "frames_sequence",
    "mot_sequence",
    "open_sequences",
    "track_sequence",
    "video_sequence",
]


@dataclass
class Sequence:
    """Frames to track: ``frames()`` yields BGR uint8 frames; ``gt`` when the input has it."""

    name: str
    frames: Callable[[], Iterator[np.ndarray]]
    length: int | None = None
    fps: float | None = None
    altitude_m: float | None = None
    px_per_m: float | None = None
    gt: TrackSet | None = None
    size: tuple[int, int] | None = None


def _read(path: Path) -> np.ndarray:
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise DataError(f"{path}: cannot be read as an image.")
    return image


def _images(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)


def frames_sequence(files: list[Path], name: str) -> Sequence:
    """A sequence of image files, in the given order."""
    first = _read(files[0])
    return Sequence(
        name, lambda: (_read(f) for f in files), len(files), size=(first.shape[1], first.shape[0])
    )


def video_sequence(path: str | Path) -> Sequence:
    """A video file as a sequence named after the file (its frame rate when it stores one)."""
    path = Path(path)
    fps = video_fps(path) or None
    return Sequence(path.stem, lambda: (f for _, f in iter_frames(path)), None, fps)


def mot_sequence(seq_dir: Path) -> Sequence:
    """A MOTChallenge sequence folder: frames from ``imDir`` (``img1``), seqinfo, optional GT."""
    info = read_seqinfo_fields(seq_dir)
    im_dir = seq_dir / info.get("imdir", "img1")
    if not im_dir.is_dir():
        raise DataError(f"{im_dir}: no frames folder; a MOTChallenge sequence keeps them in img1/.")
    files = _images(im_dir)
    if not files:
        raise DataError(f"{im_dir}: no images found.")
    length = int(info["seqlength"]) if info.get("seqlength") else len(files)
    if length != len(files):
        raise DataError(f"{seq_dir}: seqLength {length} but {len(files)} frames in {im_dir.name}/.")
    seq = frames_sequence(files, seq_dir.name)
    seq.fps = seqinfo_number(info, "frameRate", seq_dir)
    seq.altitude_m = seqinfo_number(info, "altitude", seq_dir)
    seq.px_per_m = seqinfo_number(info, "pxPerMetre", seq_dir)
    if (seq_dir / "gt" / "gt.txt").is_file() and info:
        seq.gt = read_gt_sequence(seq_dir)
    return seq


def open_sequences(path: str | Path) -> list[Sequence]:
    """The sequences of ``input`` (see the module docs): a MOTChallenge sequence or a folder of
    them, else what :func:`~dotloc.data.sources.resolve_input` finds (a video, or the frames of
    an image, a folder or a glob pattern, as one sequence)."""
    folder = Path(path).expanduser()
    if folder.is_dir():
        if (folder / "img1").is_dir() or (folder / "seqinfo.ini").is_file():
            return [mot_sequence(folder)]
        subs = sorted(p for p in folder.iterdir() if p.is_dir() and (p / "img1").is_dir())
        if subs:
            return [mot_sequence(p) for p in subs]
    try:
        source = resolve_input(path)
    except DataError:
        if not folder.is_dir():
            raise
        raise DataError(
            f"{folder}: no frames: expected a video, a folder of images "
            f"({', '.join(IMAGE_SUFFIXES)}), a MOTChallenge sequence (img1/ + seqinfo.ini) or a "
            "folder of sequences; track one video at a time (input=<file>)."
        ) from None
    if source.kind == "video":
        return [video_sequence(source.files[0])]
    name = folder.name if folder.is_dir() else source.root.name or "frames"
    return [frames_sequence(list(source.files), name)]


@dataclass
class TrackRun:
    """What tracking a sequence gave: rows (frame, id, x, y, conf), motions, timings."""

    rows: np.ndarray
    motions: list[np.ndarray] = field(default_factory=list)
    n_frames: int = 0
    detect_s: float = 0.0
    track_s: float = 0.0
    size: tuple[int, int] | None = None
    log: TrackLog | None = None


def track_sequence(
    frames: Iterator[np.ndarray],
    detect: Callable[[np.ndarray, int], np.ndarray],
    tracker: Any,
    counter: Any | None = None,
    out_dir: Path | None = None,
    write_video: bool = True,
    max_frames: int | None = None,
) -> TrackRun:
    """Detect and track every frame; ``detect(bgr_frame, frame_number)`` gives (N, 3) points.

    ``tracker``: dotloc's :class:`~dotloc.tracking.tracker.Tracker` or anything with its
    interface (:mod:`dotloc.tracking.trackers`).

    With ``counter`` (a VideoCounter built on ``tracker``), its outputs (annotated video,
    positions / crossings CSV and GeoJSON) go into ``out_dir``.
    """
    run = TrackRun(np.zeros((0, 5)))
    log = counter.track_log if counter is not None else TrackLog()

    def source() -> Iterator[tuple[np.ndarray, np.ndarray]]:
        for t, frame in enumerate(frames, start=1):
            if max_frames is not None and t > max_frames:
                return
            run.size = (frame.shape[1], frame.shape[0])
            start = time.perf_counter()
            det = detect(frame, t)
            run.detect_s += time.perf_counter() - start
            run.n_frames = t
            stamp = time.perf_counter()
            yield frame, det
            if counter is not None:  # the VideoCounter tracked (and drew) between the two
                run.track_s += time.perf_counter() - stamp

    if counter is not None:
        counter.run(source(), out_dir, write_video=write_video)
    else:
        for frame, det in source():
            start = time.perf_counter()
            tracker.update(det, frame)
            log.record(tracker)
            run.track_s += time.perf_counter() - start
    run.log = log
    run.rows = log.rows()
    run.motions = log.motions if log.motions else [IDENTITY.copy()]
    return run
