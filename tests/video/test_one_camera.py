"""One camera model: the DJI Mini 2's focal length, defined once, and what is derived from it."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from dotloc.data.synthetic import camera as synthetic_camera
from dotloc.data.synthetic.flights import flight_config, render_flight, write_flights
from dotloc.errors import ConfigError
from dotloc.track.track_task import _scale
from dotloc.tracking.mot import read_gt_root, read_seqinfo_fields
from dotloc.tracking.run import Sequence, open_sequences
from dotloc.video.camera import (
    DJI_MINI_2_FOCAL_PX,
    PinholeCamera,
    camera_from_config,
    ground_px_per_metre,
)

REPO = Path(__file__).resolve().parents[2]


def test_the_focal_length_reads_83_degrees_as_the_4_3_sensors_diagonal():
    # 3840 px across the full sensor width: the 4:3 sensor is 3840 x 2880 at that scale
    half_diagonal = math.hypot(3840, 2880) / 2
    assert 2 * math.degrees(math.atan(half_diagonal / DJI_MINI_2_FOCAL_PX)) == pytest.approx(83.0)
    assert DJI_MINI_2_FOCAL_PX == pytest.approx(1920 / (math.tan(math.radians(41.5)) * 0.8))
    assert DJI_MINI_2_FOCAL_PX == pytest.approx(2712.71, abs=0.01)
    cam = PinholeCamera.dji_mini_2()
    assert cam.fx == cam.fy == DJI_MINI_2_FOCAL_PX
    assert camera_from_config({}).fx == DJI_MINI_2_FOCAL_PX  # the video.camera preset
    assert PinholeCamera.dji_mini_2(1920, 1080).fx == pytest.approx(DJI_MINI_2_FOCAL_PX / 2)
    # the same camera from its field of view, as a user would give it
    dfov = PinholeCamera.from_fov(3840, 2880, dfov_deg=83.0)
    assert dfov.fx == pytest.approx(DJI_MINI_2_FOCAL_PX)


def test_ground_scale_from_the_altitude():
    assert ground_px_per_metre(50.0) == pytest.approx(2712.7065 / 50.0)
    assert ground_px_per_metre(50.0, focal_px=1000.0) == 20.0
    for bad in (0.0, -3.0, float("nan")):
        with pytest.raises(ConfigError, match="altitude must be a positive number"):
            ground_px_per_metre(bad)


def test_the_synthetic_world_scale_and_head_size_derive_from_the_camera():
    assert synthetic_camera.WORLD_SCALE == pytest.approx(0.8)
    assert synthetic_camera.FOCAL_PX == pytest.approx(0.8 * DJI_MINI_2_FOCAL_PX)
    # the pixels the generator renders: 0.15 world m heads, 12.5 px at 26 m (as before)
    assert synthetic_camera.head_diameter_px(26.0) == pytest.approx(12.52, abs=0.01)
    assert synthetic_camera.HEAD_PX_AT_1M == pytest.approx(0.12 * DJI_MINI_2_FOCAL_PX)
    train = OmegaConf.load(REPO / "conf" / "train.yaml")
    assert train.targets.head_px_at_1m == round(synthetic_camera.HEAD_PX_AT_1M, 1) == 325.5
    assert synthetic_camera.camera_px_per_metre(60.0) == ground_px_per_metre(60.0)


def test_a_flights_px_per_metre_is_the_cameras_at_its_altitude(tmp_path):
    config = flight_config(n_flights=1, seed=2, image_size=(96, 64))
    (seq_dir,) = write_flights(tmp_path, config, n_frames=2, write_images=False)
    info = read_seqinfo_fields(seq_dir)
    altitude = next(render_flight(config, 1, 2)).altitude
    assert float(info["altitude"]) == pytest.approx(altitude, abs=0.05)
    assert float(info["pxpermetre"]) == pytest.approx(ground_px_per_metre(altitude), abs=1e-4)
    # the world is drawn at 4/5 of it
    assert float(info["pxpermetre"]) * 0.8 == pytest.approx(
        synthetic_camera.pixels_per_metre(altitude), abs=1e-3
    )
    # written through dotloc.tracking.mot: read back with its reader
    (gt,) = read_gt_root(tmp_path)
    assert gt.length == 2 and int(info["seqlength"]) == 2 and gt.n_ids > 0


def test_the_tracker_scale_without_px_per_metre_is_the_cameras():
    seq = Sequence("s", lambda: iter(()), altitude_m=80.0)
    cfg = OmegaConf.create({"altitude_m": None, "focal_px": None})
    assert _scale(cfg, seq) == pytest.approx(DJI_MINI_2_FOCAL_PX / 80.0)
    cfg.focal_px = 1356.0
    assert _scale(cfg, seq) == pytest.approx(1356.0 / 80.0)
    seq.px_per_m = 12.5
    assert _scale(cfg, seq) == 12.5


def test_a_flight_opens_with_its_seqinfo(tmp_path):
    config = flight_config(n_flights=1, seed=3, image_size=(96, 64))
    (seq_dir,) = write_flights(tmp_path, config, n_frames=2)
    (seq,) = open_sequences(seq_dir)
    info = read_seqinfo_fields(seq_dir)
    assert seq.px_per_m == float(info["pxpermetre"]) and seq.altitude_m == float(info["altitude"])
    assert seq.fps == 1.0 and seq.length == 2 and seq.size == (96, 64)
    assert seq.gt is not None and seq.gt.length == 2


def test_the_focal_length_is_written_in_one_place():
    found = set()
    for folder in ("src", "conf"):
        for path in (REPO / folder).rglob("*"):
            if path.is_file() and path.suffix in (".py", ".yaml", ".yml"):
                text = path.read_text(encoding="utf-8", errors="replace")
                if "2712" in text or "2170" in text:
                    found.add(path.relative_to(REPO).as_posix())
    assert found == {"src/dotloc/video/camera.py"}
