"""Per-frame drone telemetry: position, relative altitude, gimbal pitch and camera heading.

:func:`read_telemetry` reads a DJI ``.SRT`` subtitle file (see :mod:`dotloc.video.srt`) or a
CSV flight log, and :class:`Telemetry` interpolates it to frame times.

CSV columns
-----------
Canonical names, with the aliases accepted for each (case-insensitive; a unit in parentheses
or brackets after the name, such as ``(feet)``, ``[ft]``, ``(millisecond)``, is converted):

* ``time_s`` (seconds from the video start) **or** ``frame`` (frame index) -- one is required.
  Aliases: ``time``, ``t``, ``seconds``, ``offsettime``, ``osd.flytime``, ``time(millisecond)``
  (AirData); ``frame_index``, ``framecnt``.
* ``rel_alt`` -- required: metres above the take-off point. Aliases: ``relative_altitude``,
  ``height_above_takeoff`` (AirData), ``osd.height`` (DJI flight-record CSV), ``height``,
  ``ascent`` and, last, ``altitude`` (recorded in ``Telemetry.notes`` when used).
* ``lat``, ``lon`` -- optional (without them, no latitude / longitude). Aliases:
  ``latitude``, ``longitude``, ``lng``, ``long``, ``osd.latitude``, ``osd.longitude``.
* ``gimbal_pitch`` -- optional (default ``default_pitch``, -90 = nadir). Aliases:
  ``gimbal.pitch``, ``gb_pitch``, ``camera_pitch``.
* ``yaw`` -- optional camera heading, degrees clockwise from north (default ``default_yaw``).
  Gimbal heading is preferred to the aircraft's: ``gimbal_yaw``, ``gimbal_heading`` (AirData),
  ``gimbal.yaw``, ``gb_yaw``, then ``yaw``, ``heading``, ``compass_heading`` (AirData),
  ``osd.yaw``, ``drone_yaw``.

If an ``isvideo`` column is present (AirData, ``camera.isvideo`` in DJI logs) and
``recording`` is not ``None``, times are shifted so that 0 is the start of recording number
``recording`` (0 = the first), which is when the video's first frame was taken.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dotloc.errors import DataError
from dotloc.video.ground_mapping import CameraPose

FIELD_ALIASES: dict[str, tuple[str, ...]] = {
    "time_s": ("time_s", "time", "t", "seconds", "elapsed_s", "offsettime", "osd.flytime"),
    "frame": ("frame", "frame_index", "frame_idx", "framecnt"),
    "lat": ("lat", "latitude", "osd.latitude", "gps.latitude"),
    "lon": ("lon", "lng", "long", "longitude", "longtitude", "osd.longitude", "gps.longitude"),
    "rel_alt": (
        "rel_alt",
        "relative_altitude",
        "height_above_takeoff",
        "osd.height",
        "height",
        "ascent",
        "altitude",
    ),
    "gimbal_pitch": ("gimbal_pitch", "gimbal.pitch", "gb_pitch", "camera_pitch", "gimbalpitch"),
    "yaw": (
        "gimbal_yaw",
        "gimbal_heading",
        "gimbal.yaw",
        "gb_yaw",
        "yaw",
        "heading",
        "compass_heading",
        "osd.yaw",
        "drone_yaw",
    ),
    "isvideo": ("isvideo", "camera.isvideo", "is_video"),
}

UNIT_SCALE = {
    "": 1.0,
    "m": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "metres": 1.0,
    "ft": 0.3048,
    "feet": 0.3048,
    "foot": 0.3048,
    "s": 1.0,
    "sec": 1.0,
    "second": 1.0,
    "seconds": 1.0,
    "ms": 1e-3,
    "millisecond": 1e-3,
    "milliseconds": 1e-3,
    "deg": 1.0,
    "degree": 1.0,
    "degrees": 1.0,
}

_HEADER = re.compile(r"^\s*([^\(\[]*?)\s*(?:[\(\[]\s*([^\)\]]*?)\s*[\)\]])?\s*$")


@dataclass
class Telemetry:
    """Telemetry samples, one per row / subtitle, on a common time axis (seconds).

    ``frame`` holds frame indices when the source gives them (SRT ``FrameCnt`` or a CSV frame
    column); ``notes`` records the choices made while reading (fields defaulted, aliases used).
    """

    time_s: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    rel_alt: np.ndarray
    gimbal_pitch: np.ndarray
    yaw: np.ndarray
    frame: np.ndarray | None = None
    source: str = ""
    notes: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        n = len(self.time_s)
        for name in ("lat", "lon", "rel_alt", "gimbal_pitch", "yaw"):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,):
                raise DataError(
                    f"Telemetry {self.source}: '{name}' has {arr.shape} values, time has {n}."
                )
            setattr(self, name, arr)
        self.time_s = np.asarray(self.time_s, dtype=float)
        if n == 0:
            raise DataError(f"Telemetry {self.source or '(in memory)'} holds no samples.")
        if np.any(np.diff(self.time_s) < 0):
            order = np.argsort(self.time_s, kind="stable")
            for name in ("time_s", "lat", "lon", "rel_alt", "gimbal_pitch", "yaw"):
                setattr(self, name, getattr(self, name)[order])
            if self.frame is not None:
                self.frame = np.asarray(self.frame)[order]
            self.notes.append("samples were not in time order; sorted by time")

    def __len__(self) -> int:
        return len(self.time_s)

    def poses_at(self, times_s: np.ndarray) -> list[CameraPose]:
        """Camera poses linearly interpolated at ``times_s`` (yaw across the +-180 wrap).

        Times outside the telemetry's span take the first / last sample, with a warning.
        """
        return self._interpolate(
            self.time_s, np.atleast_1d(np.asarray(times_s, dtype=float)), "time"
        )

    def poses_at_frames(self, frames: np.ndarray, fps: float) -> list[CameraPose]:
        """Camera poses of frame indices: by frame number when known, else at ``frame / fps``."""
        frames = np.atleast_1d(np.asarray(frames, dtype=float))
        if self.frame is not None:
            return self._interpolate(np.asarray(self.frame, dtype=float), frames, "frame")
        if fps <= 0:
            raise DataError(f"fps must be positive to time frames; got {fps}.")
        return self.poses_at(frames / fps)

    def _interpolate(self, axis: np.ndarray, at: np.ndarray, what: str) -> list[CameraPose]:
        outside = int(np.sum((at < axis[0] - 1e-9) | (at > axis[-1] + 1e-9)))
        if outside:
            warnings.warn(
                f"Telemetry {self.source}: {outside} of {at.size} requested {what}s lie outside "
                f"its span [{axis[0]:g}, {axis[-1]:g}]; they take the nearest sample.",
                stacklevel=3,
            )
        yaw = np.degrees(np.unwrap(np.radians(self.yaw)))
        cols = [
            np.interp(at, axis, v)
            for v in (self.rel_alt, self.gimbal_pitch, yaw, self.lat, self.lon)
        ]
        alt, pitch, yaw_i, lat, lon = cols
        yaw_i = (yaw_i + 180.0) % 360.0 - 180.0
        return [
            CameraPose(float(a), float(p), float(y), float(la), float(lo))
            for a, p, y, la, lo in zip(alt, pitch, yaw_i, lat, lon, strict=True)
        ]


def read_telemetry(
    path: str | Path,
    default_pitch: float = -90.0,
    default_yaw: float = 0.0,
    recording: int | None = 0,
) -> Telemetry:
    """Read telemetry from a DJI ``.SRT`` subtitle file or a CSV flight log (by extension).

    Fields the file lacks (often gimbal pitch and yaw in SRTs) take ``default_pitch`` /
    ``default_yaw``, and a note says so.
    """
    path = Path(path)
    if not path.is_file():
        raise DataError(f"Telemetry file {path} does not exist.")
    suffix = path.suffix.lower()
    if suffix == ".srt":
        from dotloc.video.srt import read_srt

        return read_srt(path, default_pitch=default_pitch, default_yaw=default_yaw)
    if suffix in (".csv", ".txt"):
        return read_telemetry_csv(path, default_pitch, default_yaw, recording)
    raise DataError(f"Telemetry file {path}: unknown extension {path.suffix!r}; use .srt or .csv.")


def _split_header(name: str) -> tuple[str, str]:
    m = _HEADER.match(name.replace("\ufeff", ""))
    key, unit = (m.group(1), m.group(2) or "") if m else (name, "")
    return key.strip().lower().replace(" ", "_"), unit.strip().lower()


def read_telemetry_csv(
    path: str | Path,
    default_pitch: float = -90.0,
    default_yaw: float = 0.0,
    recording: int | None = 0,
) -> Telemetry:
    """Read a telemetry CSV (see module docs for columns, aliases and units)."""
    path = Path(path)
    with path.open(newline="", encoding="utf-8-sig", errors="replace") as fh:
        rows = list(csv.reader(fh))
    rows = [r for r in rows if any(c.strip() for c in r)]
    if len(rows) < 2:
        raise DataError(f"Telemetry CSV {path} needs a header row and at least one data row.")
    header = [_split_header(h) for h in rows[0]]
    notes: list[str] = []
    columns: dict[str, tuple[int, float, str]] = {}
    for canon, aliases in FIELD_ALIASES.items():
        for alias in aliases:
            hits = [i for i, (key, _) in enumerate(header) if key == alias]
            if hits:
                i = hits[0]
                unit = header[i][1]
                if unit not in UNIT_SCALE:
                    raise DataError(
                        f"Telemetry CSV {path}: column '{rows[0][i]}' has unknown unit {unit!r}; "
                        f"known units: {', '.join(sorted(u for u in UNIT_SCALE if u))}."
                    )
                columns[canon] = (i, UNIT_SCALE[unit], rows[0][i])
                break
    if "time_s" not in columns and "frame" not in columns:
        raise DataError(
            f"Telemetry CSV {path} has no time or frame column; name one 'time_s' (seconds) or "
            "'frame' (accepted aliases: "
            f"{', '.join(FIELD_ALIASES['time_s'] + FIELD_ALIASES['frame'])})."
        )
    if "rel_alt" not in columns:
        raise DataError(
            f"Telemetry CSV {path} has no relative-altitude column; name it 'rel_alt' (metres) "
            f"(accepted aliases: {', '.join(FIELD_ALIASES['rel_alt'])})."
        )
    if header[columns["rel_alt"][0]][0] == "altitude":
        notes.append(f"column '{columns['rel_alt'][2]}' taken as height above take-off")

    def column(canon: str) -> np.ndarray | None:
        if canon not in columns:
            return None
        i, scale, name = columns[canon]
        out = np.empty(len(rows) - 1)
        for line, row in enumerate(rows[1:], start=2):
            text = row[i].strip() if i < len(row) else ""
            if canon == "isvideo" and text.lower() in ("true", "false"):
                text = "1" if text.lower() == "true" else "0"
            try:
                out[line - 2] = float(text) * scale if text else math.nan
            except ValueError:
                raise DataError(
                    f"Telemetry CSV {path}, line {line}: column '{name}' holds {text!r}, "
                    "not a number."
                ) from None
        return out

    frame = column("frame")
    time_s = column("time_s")
    if time_s is None:
        time_s = frame.astype(float)
        notes.append("no time column: samples are placed by frame index")
    if np.isnan(time_s).any():
        bad = int(np.flatnonzero(np.isnan(time_s))[0]) + 2
        raise DataError(f"Telemetry CSV {path}, line {bad}: the time/frame value is empty.")
    isvideo = column("isvideo")
    if isvideo is not None and recording is not None and "time_s" in columns:
        on = np.nan_to_num(isvideo) > 0.5
        starts = np.flatnonzero(on & ~np.concatenate([[False], on[:-1]]))
        if recording >= len(starts):
            raise DataError(
                f"Telemetry CSV {path}: recording {recording} requested but the "
                f"'{columns['isvideo'][2]}' column shows {len(starts)} recording(s); "
                "pass recording=None to keep the log's own times."
            )
        t0 = time_s[starts[recording]]
        time_s = time_s - t0
        notes.append(f"times shifted by {-t0:g} s so that recording {recording} starts at 0")
    n = len(time_s)
    lat, lon = column("lat"), column("lon")
    if lat is None or lon is None:
        notes.append("no latitude/longitude columns: positions are relative to the drone only")
        lat = lon = np.full(n, math.nan)
    pitch = column("gimbal_pitch")
    if pitch is None:
        notes.append(f"no gimbal pitch column: pitch = {default_pitch} deg")
        pitch = np.full(n, float(default_pitch))
    yaw = column("yaw")
    if yaw is None:
        notes.append(f"no yaw/heading column: yaw = {default_yaw} deg")
        yaw = np.full(n, float(default_yaw))
    lat, lon = _zero_fix_to_nan(lat, lon, notes)
    return Telemetry(
        time_s=time_s,
        lat=lat,
        lon=lon,
        rel_alt=column("rel_alt"),
        gimbal_pitch=pitch,
        yaw=yaw,
        frame=frame,
        source=str(path),
        notes=notes,
    )


def _zero_fix_to_nan(
    lat: np.ndarray, lon: np.ndarray, notes: list[str]
) -> tuple[np.ndarray, np.ndarray]:
    """DJI writes 0, 0 before a GPS fix: make those samples unknown, not the Gulf of Guinea."""
    zero = (lat == 0.0) & (lon == 0.0)
    if zero.any():
        lat, lon = lat.copy(), lon.copy()
        lat[zero] = lon[zero] = math.nan
        notes.append(
            f"{int(zero.sum())} sample(s) with latitude = longitude = 0 (no GPS fix) set to unknown"
        )
    return lat, lon
