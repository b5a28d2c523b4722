"""End to end: VideoCounter on synthetic videos with an oracle detector and telemetry."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.tracker import Tracker
from dotloc.tracking.video_counter import VideoCounter
from dotloc.video.camera import PinholeCamera
from dotloc.video.geo import enu_to_latlon, latlon_to_enu
from dotloc.video.ground_mapping import CameraPose
from dotloc.video.outputs import read_points_csv
from dotloc.video.telemetry import read_telemetry

from .scenes import linear_positions, make_scene, truth_counts

SIZE = (320, 240)
# f = 200 px at 40 m: 0.2 m per pixel at nadir.
CAMERA = PinholeCamera(200.0, 200.0, 160.0, 120.0, *SIZE)
ALT = 40.0
LAT0, LON0 = 50.0614, 19.9366
FPS = 10.0


def _write_telemetry(path, north_per_frame: float, n_frames: int, every: int = 1) -> None:
    lines = ["time_s,latitude,longitude,rel_alt,gimbal_pitch,yaw"]
    for t in range(0, n_frames + every, every):
        lat, lon = enu_to_latlon(0.0, north_per_frame * t, LAT0, LON0)
        lines.append(f"{t / FPS},{float(lat):.10f},{float(lon):.10f},{ALT},-90,0")
    path.write_text("\n".join(lines) + "\n")


def test_hovering_drone_counts_maps_and_writes_outputs(tmp_path) -> None:
    n_frames = 30
    starts = [(40, 60), (80, 190), (120, 70), (200, 180), (240, 50), (280, 100)]
    vels = [(0, 4), (0, -4), (1, 3), (0, -3), (-1, 4), (0, 0)]
    xy = linear_positions(np.array(starts), np.array(vels), n_frames)
    scene = make_scene(xy, SIZE)
    _write_telemetry(tmp_path / "tel.csv", 0.0, n_frames, every=5)
    counter = VideoCounter(
        tracker=Tracker(max_distance=8, compensate="phase_correlation"),
        camera=CAMERA,
        telemetry=read_telemetry(tmp_path / "tel.csv"),
        fps=FPS,
    )
    result = counter.run(scene.pairs(), out_dir=tmp_path / "out", keep_frames=True)

    assert result.counts == truth_counts(xy, SIZE, 120.0) == {"down": 3, "up": 2}
    assert counter.line_y == 120.0 and result.n_frames == n_frames
    for c in result.crossings:
        # Nadir, yaw 0: 0.2 m per pixel, east to the right, north up.
        assert c.east_m == pytest.approx((c.x_px - 160) * ALT / 200)
        assert c.north_m == pytest.approx(-(c.y_px - 120) * ALT / 200)
        lat, lon = enu_to_latlon(c.east_m, c.north_m, LAT0, LON0)
        assert (c.lat, c.lon) == (
            pytest.approx(float(lat), abs=1e-9),
            pytest.approx(float(lon), abs=1e-9),
        )
        assert c.track_id > 0 and c.direction in ("down", "up")
    assert len({(c.track_id, c.direction) for c in result.crossings}) == 5

    out = result.outputs
    assert set(out) == {
        "video",
        "positions_csv",
        "positions_geojson",
        "crossings_csv",
        "crossings_geojson",
        "density_png",
    }
    cap = cv2.VideoCapture(str(out["video"]))
    assert int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == n_frames
    ok, first = cap.read()
    cap.release()
    assert ok and first.shape == (240, 320, 3)
    positions = read_points_csv(out["positions_csv"])
    assert len(positions) == sum(len(d) for d in scene.detections)
    assert sum(f.crossings != [] for f in result.frames) >= 1
    assert len(json.loads(out["positions_geojson"].read_text())["features"]) == len(positions)
    crossings = read_points_csv(out["crossings_csv"])
    assert [(c.frame, c.track_id, c.direction) for c in crossings] == [
        (c.frame, c.track_id, c.direction) for c in result.crossings
    ]
    geo = json.loads(out["crossings_geojson"].read_text())
    assert all(f["geometry"]["type"] == "Point" for f in geo["features"])
    assert cv2.imread(str(out["density_png"])) is not None


def _flyover(n_frames: int = 40):
    """The drone flies north at 1 m per frame over 36 people standing on a grid."""
    east = np.repeat(np.arange(-25.0, 26.0, 10.0), 6)
    north = np.tile(np.arange(3.0, 34.0, 6.0), 6)
    t = np.arange(n_frames)[:, None]
    x = np.broadcast_to(160 + east / 0.2, (n_frames, east.size))
    y = 120 - (north[None] - t * 1.0) / 0.2
    xy = np.stack([x, y], axis=-1)
    offsets = np.stack([np.zeros(n_frames), -5 * np.arange(n_frames)], axis=1)
    return make_scene(xy, SIZE, offsets, noise_px=0.1), xy, east, north


@pytest.mark.parametrize("kind", ["tracks", "paper"])
def test_flyover_counts_everyone_once_at_their_ground_position(tmp_path, kind: str) -> None:
    n_frames = 40
    scene, xy, east, north = _flyover(n_frames)
    _write_telemetry(tmp_path / "tel.csv", 1.0, n_frames, every=4)
    counter = VideoCounter(
        counter=kind,
        tracker=Tracker(max_distance=4, compensate="phase_correlation"),
        paper_radius=8,
        camera=CAMERA,
        telemetry=read_telemetry(tmp_path / "tel.csv"),
        fps=FPS,
    )
    result = counter.run(scene.pairs(), out_dir=tmp_path / kind)
    # The paper's use case: the drone moves against the (here standing) crowd, so every person
    # passes the line downwards once.
    assert truth_counts(xy, SIZE, 120.0) == {"down": 36, "up": 0}
    assert result.counts == {"down": 36, "up": 0}
    # The counted people's map: back to metres from the first GPS fix = the true positions.
    lat = np.array([c.lat for c in result.crossings])
    lon = np.array([c.lon for c in result.crossings])
    e, n = latlon_to_enu(lat, lon, LAT0, LON0)
    found = np.stack([e, n], axis=1)
    truth = np.stack([east, north], axis=1)
    dist = np.linalg.norm(found[:, None] - truth[None], axis=2)
    assert dist.min(axis=1).max() < 0.1
    assert len(set(dist.argmin(axis=1))) == 36
    assert "density_png" in result.outputs


def test_detections_only_without_camera(tmp_path) -> None:
    xy = linear_positions(np.array([[100, 100], [200, 140]]), np.array([[0, 3], [0, -3]]), 15)
    scene = make_scene(xy, SIZE)
    counter = VideoCounter(tracker=Tracker(max_distance=6, compensate="phase_correlation"), fps=FPS)
    result = counter.run(scene.pairs(with_frames=False), out_dir=tmp_path, frame_size=SIZE)
    assert result.counts == {"down": 1, "up": 1}
    assert "video" not in result.outputs and "density_png" not in result.outputs
    assert any("density.png not written" in n for n in result.notes)
    rows = read_points_csv(result.outputs["positions_csv"])
    assert rows and all(np.isnan(r.east_m) and np.isnan(r.lat) for r in rows)


def test_fixed_pose_scaled_camera_and_above_horizon_notes() -> None:
    big = PinholeCamera(400.0, 400.0, 320.0, 240.0, 640, 480)  # calibrated at 640x480
    counter = VideoCounter(camera=big, pose=CameraPose(ALT, pitch_deg=-10.0), render=False)
    frame = np.zeros((240, 320, 3), np.uint8)
    res = counter.step(frame, np.array([[160.0, 10.0, 1.0], [160.0, 230.0, 1.0]]))
    assert any("scaled to the 320x240 frames" in n for n in counter.notes)
    # Row 10 is 110 px above centre: 28.8 deg up, above the horizon of a 10 deg-down camera.
    assert res.n_above_horizon == 1 and np.isnan(res.points[0].north_m)
    assert res.points[1].north_m > 0 and res.annotated is None


def test_configuration_errors() -> None:
    with pytest.raises(ConfigError, match="needs a camera"):
        VideoCounter(pose=CameraPose(30.0))
    with pytest.raises(ConfigError, match="'tracks' or 'paper'"):
        VideoCounter(counter="sort")
    counter = VideoCounter(render=False)
    counter.step(np.zeros((240, 320, 3), np.uint8), None)
    with pytest.raises(ConfigError, match="earlier frames were 320x240"):
        counter.step(np.zeros((100, 100, 3), np.uint8), None)


def test_frames_before_take_off_are_not_mapped_and_noted(tmp_path) -> None:
    path = tmp_path / "tel.csv"
    path.write_text("time_s,rel_alt\n0,0\n0.2,0\n0.3,20\n1,20\n")
    counter = VideoCounter(camera=CAMERA, telemetry=read_telemetry(path), fps=FPS, render=False)
    det = np.array([[100.0, 100.0, 1.0]])
    results = [counter.step(None, det, frame_size=SIZE) for _ in range(6)]
    mapped = [not np.isnan(r.points[0].east_m) for r in results]
    assert mapped == [False, False, False, True, True, True]  # 0.3 s = frame 3 is airborne
    result = counter.run([], frame_size=SIZE)
    assert any("3 frame(s) had no usable altitude" in n for n in result.notes)


def test_frame_step_numbers_frames_and_times_of_the_video() -> None:
    counter = VideoCounter(fps=30.0, frame_step=3, render=False)
    results = [counter.step(None, np.array([[5.0, 5.0, 1.0]]), frame_size=SIZE) for _ in range(3)]
    assert [r.frame for r in results] == [0, 3, 6]
    assert [r.time_s for r in results] == pytest.approx([0.0, 0.1, 0.2])
    assert results[2].points[0].frame == 6
