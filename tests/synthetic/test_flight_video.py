"""A synthetic flight written as an mp4 with a DJI-style SRT, read back by dotloc's video reader
and telemetry parser: the frame count, the altitude, the frame numbers and the positions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dotloc.data.synthetic.camera import CameraPose
from dotloc.data.synthetic.flight_video import (
    METRES_PER_DEGREE,
    ORIGIN,
    TelemetrySample,
    flight_telemetry,
    render_flight_video,
    srt_text,
)
from dotloc.data.synthetic.flights import flight_config
from dotloc.data.synthetic.sequence import plan_sequences
from dotloc.entry_points.make_synthetic import main as make_synthetic
from dotloc.errors import ConfigError
from dotloc.video.srt import parse_srt
from dotloc.video.telemetry import read_telemetry
from dotloc.video.video_io import iter_frames, video_fps


def test_the_written_flight_reads_back(tmp_path):
    config = flight_config(1, seed=2, image_size=(160, 96))
    altitude = plan_sequences(config)[0].altitude
    video, srt = render_flight_video(config, 1, 4, tmp_path / "flight", fps=2.0)
    assert (video.name, srt.name) == ("flight.mp4", "flight.SRT")
    frames = list(iter_frames(video))
    assert len(frames) == 4 and frames[0][1].shape == (96, 160, 3)
    assert video_fps(video) == pytest.approx(2.0)
    telemetry = read_telemetry(srt)
    assert len(telemetry.time_s) == 4
    assert np.allclose(telemetry.time_s, [0.0, 0.5, 1.0, 1.5])
    assert np.allclose(telemetry.rel_alt, altitude)
    assert list(telemetry.frame) == [0, 1, 2, 3]  # FrameCnt 1.. placed on frames 0..
    assert np.allclose(telemetry.gimbal_pitch, -90.0)
    assert np.isfinite(telemetry.lat).all() and np.isfinite(telemetry.lon).all()


def test_positions_follow_the_view_centre_over_the_ground():
    px_per_m = 10.0
    poses = [CameraPose(0.0, 0.0, 0.0), CameraPose(100.0, 0.0, 0.0), CameraPose(100.0, 50.0, math.pi / 2)]
    samples = flight_telemetry(poses, px_per_m, 61.5)
    lat0, lon0 = ORIGIN
    assert (samples[0].latitude, samples[0].longitude) == (lat0, lon0)
    east = (samples[1].longitude - lon0) * METRES_PER_DEGREE * math.cos(math.radians(lat0))
    assert east == pytest.approx(10.0)  # 100 world px at 10 px/m
    south = (lat0 - samples[2].latitude) * METRES_PER_DEGREE
    assert south == pytest.approx(5.0)
    assert samples[2].yaw == pytest.approx(90.0) and samples[2].rel_alt == 61.5
    assert flight_telemetry([CameraPose(0, 0, 1.5 * math.pi)], px_per_m, 60)[0].yaw == pytest.approx(-90.0)


def test_the_srt_text_is_in_the_bracketed_dji_format():
    text = srt_text([TelemetrySample(50.1, 19.9, 61.5, 12.34)] * 2, fps=1.0)
    first = text.split("\n\n")[0].splitlines()
    assert first[:3] == ["1", "00:00:00,000 --> 00:00:01,000",
                         '<font size="28">FrameCnt: 1, DiffTime: 1000ms']
    assert "[rel_alt: 61.500 abs_alt: 271.500] [gb_yaw: 12.3 gb_pitch: -90.0 gb_roll: 0.0]" in text
    telemetry = parse_srt(text)
    assert telemetry.lat[1] == pytest.approx(50.1) and telemetry.yaw[0] == pytest.approx(12.3)
    with pytest.raises(ConfigError, match="fps must be a positive number"):
        srt_text([], fps=0)


def test_bad_flight_options_are_refused():
    config = flight_config(1)
    with pytest.raises(ConfigError, match="n_frames must be >= 2"):
        render_flight_video(config, 1, 1, "unused")
    with pytest.raises(ConfigError, match=r"sequence index 9 is outside 1\.\."):
        render_flight_video(config, 9, 4, "unused")


def test_make_synthetic_writes_the_flight_video(tmp_path, capsys):
    status = make_synthetic(["--flight-video", str(tmp_path / "f.mp4"), "--flight-frames", "2",
                             "--image-size", "128", "64"])
    assert status == 0
    assert f"wrote {tmp_path / 'f.mp4'}, {tmp_path / 'f.SRT'}" in capsys.readouterr().out
    assert len(list(iter_frames(tmp_path / "f.mp4"))) == 2
    assert len(read_telemetry(tmp_path / "f.SRT").time_s) == 2
