"""Telemetry whose duration does not match the video (an SRT of a 50x longer clip, a log that
ends early) gets a note, in the counter's notes and as a warning; a matching one gets none."""

from __future__ import annotations

import pytest

from dotloc.tracking.video_counter import VideoCounter
from dotloc.video import PinholeCamera
from dotloc.video.srt import parse_srt
from dotloc.video.telemetry import read_telemetry
from dotloc.video.telemetry_checks import note_duration_mismatch

from .test_video_inputs import _csv, _srt


def _counter(tel, duration_s: float) -> VideoCounter:
    return VideoCounter(
        camera=PinholeCamera.dji_mini_2(), telemetry=tel, fps=30.0, duration_s=duration_s
    )


def test_an_srt_of_a_50_times_longer_clip_gets_a_note() -> None:
    tel = parse_srt(_srt([(i / 3, i + 1, 50.0) for i in range(301)]))  # 100 s
    with pytest.warns(UserWarning, match=r"spans 100.0 s but the video lasts 2.0 s \(50.0x\)"):
        counter = _counter(tel, 2.0)
    assert any("is it this video's log?" in note for note in counter.notes)


def test_a_log_ending_well_before_the_video_gets_a_note(tmp_path) -> None:
    tel = read_telemetry(_csv(tmp_path, "time_s,rel_alt\n0,50\n5,50\n10,50\n"))
    with pytest.warns(UserWarning, match=r"ends at 10.0 s but the video lasts 30.0 s"):
        counter = _counter(tel, 30.0)
    assert any("frames after 10.0 s take its last sample's pose" in n for n in counter.notes)


@pytest.mark.parametrize(("end", "duration"), [(10.0, 10.0), (12.0, 10.0), (9.5, 10.0)])
def test_a_log_matching_the_video_gets_none(tmp_path, end, duration) -> None:
    tel = read_telemetry(_csv(tmp_path, f"time_s,rel_alt\n0,50\n{end},50\n"))
    before = list(tel.notes)  # the reader's own (no latitude, default pitch and yaw)
    assert note_duration_mismatch(tel, duration) is None and tel.notes == before
