"""The video path: a synthetic video on known tracks, an oracle detector, exact counts."""

from __future__ import annotations

import csv
import inspect
import json
import math

import cv2
import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.inference.predict_files import predict_video
from dotloc.inference.predict_task import COUNTER_NUMBERS, run_predict, video_options
from dotloc.tracking.tracker import Tracker
from dotloc.tracking.video_counter import VideoCounter
from dotloc.video.camera import PinholeCamera
from dotloc.video.geo import enu_to_latlon
from dotloc.video.outputs import read_points_csv
from tests.conftest import run_script

from .configs import predict_config
from .helpers import OracleDetector, truth_counts

LAT0, LON0 = 50.0614, 19.9366
ALT = 50.0


def n_video_frames(path) -> int:
    cap = cv2.VideoCapture(str(path))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    return n


def test_track_counter_matches_the_truth_in_each_direction(crossing_video, tmp_path) -> None:
    video, mp4 = crossing_video
    oracle = OracleDetector(video)
    out = tmp_path / "out"
    result = predict_video(
        oracle,
        mp4,
        out,
        counter="tracks",
        line_y=video.line_y,
        batch_size=5,
        tracker=Tracker(),
        progress=False,
    )
    truth = truth_counts(video)
    assert truth == {"down": 3, "up": 3}
    assert result.counts == truth
    assert result.n_frames == len(video.frames) == oracle.next_frame
    assert oracle.calls == [5, 5, 5, 5, 4]  # frames batched through the detector
    assert result.frame_counts == {i: len(video.points(i)) for i in range(len(video.frames))}
    assert result.fps == video.fps and result.line_y == video.line_y
    # every detection of every frame, and one crossing row per counted person
    positions = read_points_csv(out / "positions.csv")
    assert len(positions) == len(video.tracks)
    crossings = read_points_csv(out / "crossings.csv")
    assert sorted(c.direction for c in crossings) == ["down"] * 3 + ["up"] * 3
    assert len({c.track_id for c in crossings}) == 6
    assert n_video_frames(out / "annotated.mp4") == len(video.frames)
    geo = json.loads((out / "crossings.geojson").read_text())
    assert geo["type"] == "FeatureCollection" and len(geo["features"]) == 6
    assert "density_png" not in result.outputs  # nothing mapped without a pose
    assert any("not mapped" in n for n in result.notes)


def test_paper_counter_matches_the_truth_on_well_separated_people(crossing_video, tmp_path):
    video, mp4 = crossing_video
    result = predict_video(
        OracleDetector(video),
        mp4,
        tmp_path / "o",
        counter="paper",
        line_y=video.line_y,
        write_video=False,
        progress=False,
    )
    assert result.counts == truth_counts(video)
    assert not (tmp_path / "o" / "annotated.mp4").exists()


def write_telemetry(folder, kind: str):
    """A drone hovering at 50 m looking straight down, heading north: CSV or DJI SRT."""
    if kind == "csv":
        path = folder / "flight.csv"
        path.write_text(
            "time_s,latitude,longitude,rel_alt,gimbal_pitch,yaw\n"
            f"0,{LAT0},{LON0},{ALT},-90,0\n5,{LAT0},{LON0},{ALT},-90,0\n"
        )
        return path
    path = folder / "DJI_0001.SRT"
    blocks = []
    for i, (start, end) in enumerate(
        [("00:00:00,000", "00:00:01,000"), ("00:00:05,000", "00:00:05,100")]
    ):
        blocks.append(
            f'{i + 1}\n{start} --> {end}\n<font size="28">FrameCnt: {i + 1}, DiffTime: 33ms\n'
            f"2023-05-14 10:21:33.123\n[iso: 100] [shutter: 1/1000.0] [fnum: 2.8] "
            f"[latitude: {LAT0}] [longitude: {LON0}] [rel_alt: {ALT:.3f} abs_alt: 275.512] "
            f"[gb_yaw: 0.0 gb_pitch: -90.0 gb_roll: 0.0] </font>\n"
        )
    path.write_text("\n".join(blocks))
    return path


@pytest.mark.parametrize("kind", ["csv", "srt"])
def test_the_script_config_maps_people_with_a_hovering_telemetry(crossing_video, tmp_path, kind):
    video, mp4 = crossing_video
    telemetry = write_telemetry(tmp_path, kind)
    out = tmp_path / "out"
    cfg = predict_config(
        f"input={mp4}",
        f"out={out}",
        f"video.telemetry={telemetry}",
        f"video.line_y={video.line_y}",
        "batch_size=8",
        "progress=false",
    )
    summary = run_predict(cfg, detector=OracleDetector(video))

    assert summary["kind"] == "video" and summary["counter"] == "tracks"
    assert summary["counts"] == truth_counts(video) and summary["total_crossings"] == 6
    assert summary["mapped"] is True and summary["n_frames"] == len(video.frames)
    assert json.loads((out / "summary.json").read_text())["counts"] == summary["counts"]
    for key in (
        "video",
        "positions_csv",
        "positions_geojson",
        "crossings_csv",
        "crossings_geojson",
        "density_png",
        "summary_json",
    ):
        assert (out / summary["outputs"][key].rsplit("/", 1)[-1]).is_file(), key
    density = cv2.imread(str(out / "density.png"))
    assert density is not None and density.shape[0] > 100
    positions = read_points_csv(out / "positions.csv")
    assert positions and all(
        math.isfinite(p.east_m)
        and math.isfinite(p.north_m)
        and math.isfinite(p.lat)
        and math.isfinite(p.lon)
        for p in positions
    )
    # nadir, yaw 0: metres = pixels * altitude / focal length, east right, north up
    cam = PinholeCamera.dji_mini_2(*video.size)
    for c in read_points_csv(out / "crossings.csv"):
        assert c.east_m == pytest.approx((c.x_px - cam.cx) * ALT / cam.fx)
        assert c.north_m == pytest.approx(-(c.y_px - cam.cy) * ALT / cam.fy)
        lat, lon = enu_to_latlon(c.east_m, c.north_m, LAT0, LON0)
        assert (c.lat, c.lon) == (pytest.approx(float(lat)), pytest.approx(float(lon)))
    geo = json.loads((out / "positions.geojson").read_text())
    lon0, lat0 = geo["features"][0]["geometry"]["coordinates"]
    assert abs(lat0 - LAT0) < 1e-3 and abs(lon0 - LON0) < 1e-3


def test_a_fixed_pose_without_gps_maps_to_metres_only(crossing_video, tmp_path) -> None:
    video, mp4 = crossing_video
    cfg = predict_config(
        f"input={mp4}",
        f"out={tmp_path}",
        "video.pose.altitude_m=50",
        "video.write_video=false",
        f"video.line_y={video.line_y}",
        "progress=false",
    )
    summary = run_predict(cfg, detector=OracleDetector(video))
    assert summary["counts"] == truth_counts(video)
    positions = read_points_csv(tmp_path / "positions.csv")
    assert all(math.isfinite(p.east_m) for p in positions)
    assert all(math.isnan(p.lat) for p in positions)


def test_counter_none_writes_per_frame_points_of_every_second_frame(crossing_video, tmp_path):
    video, mp4 = crossing_video
    cfg = predict_config(
        f"input={mp4}",
        f"out={tmp_path}",
        "video.counter=none",
        "video.every=2",
        "video.loc_txt=true",
        "progress=false",
    )
    summary = run_predict(cfg, detector=OracleDetector(video, step=2))
    n = len(video.frames)
    assert summary["counts"] is None and summary["n_frames"] == math.ceil(n / 2)
    with open(tmp_path / "counts.csv", newline="") as fh:
        counts = {r["image"]: int(r["count"]) for r in csv.DictReader(fh)}
    assert counts == {f"crossing_{i:06d}": len(video.points(i)) for i in range(0, n, 2)}
    points = json.loads((tmp_path / "points.json").read_text())
    np.testing.assert_allclose(
        np.array(points["crossing_000004"]["points"])[:, :2], video.points(4)
    )
    assert (tmp_path / "loc" / "crossing_000004_loc.txt").is_file()
    assert n_video_frames(tmp_path / "annotated.mp4") == math.ceil(n / 2)


def test_the_blob_baseline_runs_on_a_decoded_video(crossing_video, tmp_path) -> None:
    _, mp4 = crossing_video
    cfg = predict_config(
        "baseline=blob",
        "blob.sigma=1.5",
        f"input={mp4}",
        f"out={tmp_path}",
        "video.max_frames=6",
        "video.every=3",
        "progress=false",
    )
    summary = run_predict(cfg)
    assert summary["detector"]["kind"] == "baseline" and summary["detector"]["sigma"] == 1.5
    assert summary["n_frames"] == 6 and summary["max_count"] > 0
    frames = {p.frame for p in read_points_csv(tmp_path / "positions.csv")}
    assert frames <= set(range(0, 18, 3)) and len(frames) > 1  # video frame numbers


def test_an_undecodable_video_is_a_data_error(tmp_path) -> None:
    bad = tmp_path / "broken.mp4"
    bad.write_bytes(b"\x00" * 100)
    with pytest.raises(DataError, match="broken.mp4"):
        predict_video(OracleDetector(None), bad, tmp_path / "o", progress=False)


def test_the_video_defaults_are_video_counters_and_the_config_shows_them() -> None:
    """paper_radius, minimap_size ... are defaults of VideoCounter only: predict_video and the
    task pass what the config gives, and conf/predict.yaml writes down the same values."""
    defaults = inspect.signature(VideoCounter).parameters
    video = predict_config("input=x").video
    for name in COUNTER_NUMBERS:
        assert video[name] == defaults[name].default, name
        assert name not in inspect.signature(predict_video).parameters
    built = video_options({"counter": "paper", "paper_radius": 12})["options"]
    assert built["paper_radius"] == 12.0 and "minimap_size" not in built


def test_predict_on_a_video_tracks_with_the_tracker_group_as_track_does(
    crossing_video, tiny_checkpoint, tmp_path
) -> None:
    """``src/predict.py ... tracker=dotloc_plus`` and ``src/track.py`` on the same video and
    checkpoint run one detect-and-track loop: the same tracks file, row for row."""
    _, mp4 = crossing_video
    common = [f"ckpt={tiny_checkpoint}", f"input={mp4}", "tracker=dotloc_plus", "device=cpu"]
    common += ["batch_size=1", f"paths.log_dir={tmp_path / 'logs'}"]  # one frame per call, as track
    done = run_script(
        "predict.py", [*common, "video.max_frames=12", f"out={tmp_path / 'p'}"], cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    done = run_script("track.py", [*common, "max_frames=12", f"out={tmp_path / 't'}"], cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    predicted = (tmp_path / "p" / "tracks" / "crossing.txt").read_text()
    tracked = (tmp_path / "t" / "tracks" / "crossing.txt").read_text()
    assert predicted == tracked and len(predicted.splitlines()) > 5
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert summary["outputs"]["tracks_txt"].endswith("crossing.txt")
    assert summary["n_people"] == json.loads((tmp_path / "t" / "summary.json").read_text())[
        "n_people"
    ]
    for name in ("annotated.mp4", "positions.csv", "crossings.csv"):  # predict's own outputs
        assert (tmp_path / "p" / name).is_file()


def test_the_tracker_group_and_the_old_video_tracker_names(tmp_path) -> None:
    built = video_options({"counter": "tracks"}, {"name": "dotloc", "max_distance": 12.0})
    assert isinstance(built["options"]["tracker"], Tracker)
    assert built["options"]["tracker"].max_distance == 12.0 and built["stitch"] is None
    plus = predict_config("input=x", "tracker=dotloc_plus")
    built = video_options(plus.video, plus.tracker)
    assert built["stitch"] is not None and built["options"]["tracker"].fresh_motion == "coherent"
    # the old inline names still work, and say what they are now
    old = predict_config("input=x", "video.tracker.max_distance=25")
    built = video_options(old.video, old.tracker)
    assert built["options"]["tracker"].max_distance == 25.0
    assert any("tracker.max_distance" in note for note in built["notes"])
    with pytest.raises(ConfigError, match="tracker.gate_m=..."):
        video_options({"counter": "tracks", "tracker": {"gate_m": 0.4}})
