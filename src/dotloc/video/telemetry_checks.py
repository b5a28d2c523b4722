"""Plausibility checks of telemetry: values in the wrong unit stop with a message.

A flight log in feet, milliseconds or radians whose header names no unit reads as metres,
seconds and degrees without complaint, and maps people kilometres away. These checks stop such
files, naming the column and the likely unit, and ask for the unit in the header (a unit the
header declares is converted and trusted; see :mod:`dotloc.video.telemetry`):

* altitude: a column without unit above the 120 m (400 ft) ceiling of most drone rules is
  likely feet or above sea level; with or without unit, beyond +-500 m (the highest altitude
  limit DJI firmware allows above take-off) it is refused;
* gimbal pitch: degrees in [-90, 0] (-90 straight down, 0 the horizon; 1 degree of slack for
  gimbal overshoot); a column without unit whose values all lie within +-pi/2 is likely radians;
* time: a column without unit spanning at least 100 times the video's duration with fewer than
  two samples inside the video is likely milliseconds (checked against a video by
  :func:`check_time_span`); telemetry much longer than the video, or ending well before it,
  gets a note (:func:`note_duration_mismatch`).
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np

from dotloc.errors import ConfigError, DataError
from dotloc.video.telemetry_samples import Telemetry

LEGAL_CEILING_M = 120.0
MAX_ALTITUDE_M = 500.0
PITCH_RANGE_DEG = (-90.0, 0.0)
PITCH_SLACK_DEG = 1.0
MS_SPAN_RATIO = 100.0
FEET = 0.3048


def _where(tel: Telemetry) -> str:
    if tel.kind == "srt":
        return f"SRT {tel.source}: field"
    return f"Telemetry {tel.source}: column"


def _header_key(tel: Telemetry, canon: str) -> str:
    """The column's name without its unit, for suggested headers such as ``height(ft)``."""
    return re.split(r"[\(\[]", tel.columns.get(canon, canon))[0].strip()


def check_altitude(tel: Telemetry) -> None:
    """Refuse an altitude column that is likely in feet or above sea level (see module)."""
    alt = tel.rel_alt[np.isfinite(tel.rel_alt)]
    if alt.size == 0:
        return
    name, unit = tel.columns.get("rel_alt", "rel_alt"), tel.units.get("rel_alt", "")
    high, low = float(alt.max()), float(alt.min())
    key = _header_key(tel, "rel_alt")
    if not unit and high > LEGAL_CEILING_M:
        raise DataError(
            f"{_where(tel)} '{name}' has no unit and reaches {high:g}: as metres above take-off "
            f"that is above the {LEGAL_CEILING_M:g} m (400 ft) ceiling of most drone rules, so "
            f"it is likely feet ({high:g} ft = {high * FEET:.0f} m) or height above sea level. "
            f"Name the unit in the header, '{key}(ft)' or '{key}(m)', or give the height above "
            "the take-off point."
        )
    worst = high if abs(high) >= abs(low) else low
    if abs(worst) > MAX_ALTITUDE_M:
        raise DataError(
            f"{_where(tel)} '{name}' reaches {worst:g} m relative to take-off; no drone flies more "
            f"than {MAX_ALTITUDE_M:g} m above or below its take-off point (DJI's highest "
            "altitude limit). Is it in feet, or height above sea level? Give the height above "
            "the take-off point, with its unit in the header."
        )


def check_pitch_values(pitch: np.ndarray, what: str, unit: str, error: type = DataError) -> None:
    """Refuse gimbal pitch outside [-90, 0] degrees, or likely radians when ``unit`` is ''."""
    p = np.asarray(pitch, dtype=float)
    p = p[np.isfinite(p)]
    if p.size == 0:
        return
    low, high = float(p.min()), float(p.max())
    if not unit and low < -0.05 and low >= -math.pi / 2 - 1e-3 and high <= 1e-3:
        values = f"is {low:g}" if low == high else f"ranges {low:g} to {high:g}"
        raise error(
            f"{what} {values}: as degrees the camera would look at the horizon, so the "
            "values are likely radians "
            f"({low:g} rad = {math.degrees(low):.0f} deg). Gimbal pitch is degrees in [-90, 0] "
            "(-90 straight down)."
        )
    lo, hi = PITCH_RANGE_DEG
    if low < lo - PITCH_SLACK_DEG or high > hi + PITCH_SLACK_DEG:
        bad = low if low < lo - PITCH_SLACK_DEG else high
        raise error(
            f"{what} holds {bad:g}, but gimbal pitch must be degrees in [-90, 0] (0 the horizon, "
            "-90 straight down; DJI's convention). If the log counts from straight down, or "
            "positive downwards, convert it first."
        )


def check_pitch(tel: Telemetry) -> None:
    """Refuse a gimbal-pitch column outside [-90, 0] degrees or likely in radians."""
    if "gimbal_pitch" not in tel.columns:
        return  # the configured default, checked where it is configured
    name, unit = tel.columns["gimbal_pitch"], tel.units.get("gimbal_pitch", "")
    key = _header_key(tel, "gimbal_pitch")
    try:
        check_pitch_values(tel.gimbal_pitch, f"{_where(tel)} '{name}'", unit)
    except DataError as err:
        if "radians" in str(err) and tel.kind != "srt":
            hint = f"Name the unit in the header: '{key}(rad)' or '{key}(deg)'."
            raise DataError(f"{err} {hint}") from None
        raise


def check_default_pitch(pitch: float, option: str = "video.pose.pitch_deg") -> None:
    """Refuse a configured pitch (degrees) outside [-90, 0] or that looks like radians."""
    try:
        value = float(pitch)
    except (TypeError, ValueError):
        raise ConfigError(f"{option} must be a number of degrees; got {pitch!r}.") from None
    check_pitch_values(np.array([value]), f"{option}={value:g}", "", ConfigError)


def check_plausible(tel: Telemetry) -> Telemetry:
    """Run the checks that need no video (altitude, pitch); returns ``tel``."""
    check_altitude(tel)
    check_pitch(tel)
    return tel


def check_time_span(tel: Telemetry, duration_s: float) -> None:
    """Refuse a time column without unit that is likely milliseconds, given the video's length,
    and note (:func:`note_duration_mismatch`) telemetry much longer or shorter than the video.

    Telemetry placed by frame numbers, and times whose unit the file declares, are not checked
    for milliseconds.
    """
    if not (duration_s and math.isfinite(duration_s) and duration_s > 0):
        return
    if tel.frame is not None or "time_s" not in tel.columns or tel.units.get("time_s"):
        note_duration_mismatch(tel, duration_s)
        return
    _check_milliseconds(tel, duration_s)
    note_duration_mismatch(tel, duration_s)


#: Telemetry spanning more than this times the video (and 2 s more) is likely another clip's.
LONG_RATIO = 1.5
#: Telemetry ending before this share of the video (and 2 s less) leaves the rest unposed.
SHORT_RATIO = 0.9
SLACK_S = 2.0


def note_duration_mismatch(tel: Telemetry, duration_s: float) -> str | None:
    """Append to ``tel.notes`` (and return) a note when the telemetry's time span does not
    match the video's ``duration_s``: much longer (another or a longer clip's log: its first
    seconds are used) or ending well before the video (later frames take its last sample)."""
    t = np.asarray(tel.time_s, dtype=float)
    t = t[np.isfinite(t)]
    if t.size == 0:
        return None
    start, end = float(t[0]), float(t[-1])
    span = end - start
    note = None
    if span > LONG_RATIO * duration_s + SLACK_S:
        note = (
            f"telemetry {tel.source or '(in memory)'} spans {span:.1f} s but the video lasts "
            f"{duration_s:.1f} s ({span / duration_s:.1f}x): is it this video's log? Frames take "
            f"the poses of its seconds {max(start, 0.0):.1f} to {duration_s:.1f} only."
        )
    elif end < SHORT_RATIO * duration_s - SLACK_S:
        note = (
            f"telemetry {tel.source or '(in memory)'} ends at {end:.1f} s but the video lasts "
            f"{duration_s:.1f} s: frames after {end:.1f} s take its last sample's pose (altitude, "
            f"heading), so their ground positions may be wrong."
        )
    if note is not None and note not in tel.notes:
        tel.notes.append(note)
        warnings.warn(note, stacklevel=2)
    return note


def _check_milliseconds(tel: Telemetry, duration_s: float) -> None:
    t = tel.time_s
    span = float(t[-1] - t[0])
    inside = int(np.sum((t >= 0) & (t <= duration_s)))
    if span >= MS_SPAN_RATIO * duration_s and inside < 2:
        name, key = tel.columns["time_s"], _header_key(tel, "time_s")
        raise DataError(
            f"{_where(tel)} '{name}' spans {span:g} s, but the video lasts {duration_s:g} s and "
            f"only {inside} of the {len(t)} samples fall within it: the column is likely in "
            f"milliseconds. Name the unit in the header, '{key}(ms)' or '{key}(s)'."
        )
