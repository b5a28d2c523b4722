"""A synthetic flight as a drone would record it: an mp4 and a DJI-style ``.SRT`` beside it.

The flight is one synthetic sequence flown for ``n_frames`` frames (as
:mod:`dotloc.data.synthetic.flights` renders it for tracking). The subtitle file has one block
per frame in the bracketed Mini 2 / Mini 3 format that :mod:`dotloc.video.srt` reads::

    1
    00:00:00,000 --> 00:00:01,000
    <font size="28">FrameCnt: 1, DiffTime: 1000ms
    2024-05-14 10:00:00.000
    [iso: 100] [shutter: 1/1000.0] [fnum: 1.7] [ev: 0] [focal_len: 24.00]
    [latitude: 50.061432] [longitude: 19.937412] [rel_alt: 61.500 abs_alt: 271.500]
    [gb_yaw: 12.3 gb_pitch: -90.0 gb_roll: 0.0] </font>

``rel_alt`` is the flight's altitude (the renderer's ground scale is that of the DJI Mini 2
camera at it), latitude and longitude follow the view centre over the ground (metres from the
world's origin, placed at ``origin``), ``gb_yaw`` is the view's rotation and the gimbal points
straight down. ``src/predict.py input=<flight>.mp4 video.telemetry=<flight>.SRT`` reads both.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta
from pathlib import Path

import cv2

from dotloc.data.synthetic.camera import CameraPose
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.sequence import Frame, flight_renderer
from dotloc.errors import ConfigError, DataError

#: Where the synthetic world's origin is put on the globe (Kraków's main square).
ORIGIN = (50.061432, 19.937412)
#: The take-off point's height above sea level (m): ``abs_alt = rel_alt + TAKEOFF_ASL``.
TAKEOFF_ASL = 210.0
START = datetime(2024, 5, 14, 10, 0, 0)
METRES_PER_DEGREE = 111_320.0


@dataclass(frozen=True)
class TelemetrySample:
    """One frame's telemetry: position (degrees), height above take-off (m), yaw (degrees)."""

    latitude: float
    longitude: float
    rel_alt: float
    yaw: float
    pitch: float = -90.0


def flight_telemetry(
    poses: Sequence[CameraPose],
    px_per_m: float,
    altitude: float,
    origin: tuple[float, float] = ORIGIN,
) -> list[TelemetrySample]:
    """Telemetry of each pose: the view centre (world pixels, y pointing south) in degrees
    around ``origin``, the flight's ``altitude`` and the view's rotation as the yaw."""
    lat0, lon0 = origin
    out = []
    for pose in poses:
        east, south = pose.x / px_per_m, pose.y / px_per_m
        out.append(
            TelemetrySample(
                latitude=lat0 - south / METRES_PER_DEGREE,
                longitude=lon0 + east / (METRES_PER_DEGREE * math.cos(math.radians(lat0))),
                rel_alt=float(altitude),
                yaw=(math.degrees(pose.angle) + 180.0) % 360.0 - 180.0,  # DJI: -180..180
            )
        )
    return out


def _clock(seconds: float) -> str:
    millis = round(seconds * 1000)
    hours, rest = divmod(millis, 3_600_000)
    minutes, rest = divmod(rest, 60_000)
    secs, millis = divmod(rest, 1000)
    return f"{hours:02d}:{minutes:02d}:{secs:02d},{millis:03d}"


def srt_text(samples: Sequence[TelemetrySample], fps: float, start: datetime = START) -> str:
    """The DJI-style subtitle file of ``samples``, one block per frame at ``fps``."""
    if not (math.isfinite(fps) and fps > 0):
        raise ConfigError(f"flight video: fps must be a positive number; got {fps!r}.")
    step = 1.0 / fps
    blocks = []
    for k, s in enumerate(samples):
        when = start + timedelta(seconds=k * step)
        blocks.append(
            f"{k + 1}\n{_clock(k * step)} --> {_clock((k + 1) * step)}\n"
            f'<font size="28">FrameCnt: {k + 1}, DiffTime: {round(step * 1000)}ms\n'
            f"{when:%Y-%m-%d %H:%M:%S}.{when.microsecond // 1000:03d}\n"
            "[iso: 100] [shutter: 1/1000.0] [fnum: 1.7] [ev: 0] [focal_len: 24.00] "
            f"[latitude: {s.latitude:.6f}] [longitude: {s.longitude:.6f}] "
            f"[rel_alt: {s.rel_alt:.3f} abs_alt: {s.rel_alt + TAKEOFF_ASL:.3f}] "
            f"[gb_yaw: {s.yaw:.1f} gb_pitch: {s.pitch:.1f} gb_roll: 0.0] </font>\n"
        )
    return "\n".join(blocks)


def write_flight_video(
    frames: Iterable[Frame],
    samples: Sequence[TelemetrySample],
    path: str | os.PathLike,
    fps: float,
) -> tuple[Path, Path]:
    """Write ``frames`` (RGB) as ``<path>.mp4`` (mp4v) and ``samples`` as ``<path>.SRT``;
    returns both paths.

    Raises:
        DataError: OpenCV cannot write the video, or frames and samples differ in number.
    """
    video = Path(path).with_suffix(".mp4")
    video.parent.mkdir(parents=True, exist_ok=True)
    writer, n = None, 0
    try:
        for frame in frames:
            if writer is None:
                height, width = frame.image.shape[:2]
                writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), float(fps),
                                         (width, height))
                if not writer.isOpened():
                    raise DataError(f"{video}: OpenCV cannot open an mp4v video writer here; "
                                    "check the folder and the OpenCV build.")
            writer.write(cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR))
            n += 1
    finally:
        if writer is not None:
            writer.release()
    if n != len(samples):
        raise DataError(f"{video}: {n} frames but {len(samples)} telemetry samples.")
    srt = video.with_suffix(".SRT")
    srt.write_text(srt_text(samples, fps), encoding="utf-8")
    return video, srt


def render_flight_video(
    config: SyntheticConfig,
    index: int,
    n_frames: int,
    path: str | os.PathLike,
    fps: float = 1.0,
) -> tuple[Path, Path]:
    """Render flight ``index`` (1-based, a sequence of ``config``) for ``n_frames`` frames and
    write it as ``<path>.mp4`` with its ``<path>.SRT``. The renderer's frames are one second
    apart in the world; ``fps`` only sets the video's playback rate and the subtitle times."""
    renderer = flight_renderer(config, index, n_frames, what="flight video")
    plan = renderer.plan
    samples = flight_telemetry(renderer.poses, renderer.px_per_m, plan.altitude)
    frames = (renderer.render(t) for t in range(plan.n_frames))
    return write_flight_video(frames, samples, path, fps)
