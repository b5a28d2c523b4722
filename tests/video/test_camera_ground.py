"""Pinhole camera, calibration files, ground mapping (hand-computed nadir and oblique cases)
and the local lat/lon conversion."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.video.camera import PinholeCamera
from dotloc.video.geo import enu_to_latlon, latlon_to_enu, radii_of_curvature
from dotloc.video.ground_mapping import CameraPose, ground_to_pixel, map_to_ground

CAM = PinholeCamera(1000.0, 1000.0, 960.0, 540.0, 1920, 1080)


def test_from_fov_and_dji_mini_2_defaults() -> None:
    cam = PinholeCamera.from_fov(1920, 1080, hfov_deg=90.0)
    assert cam.fx == pytest.approx(960.0) and cam.fy == cam.fx
    assert (cam.cx, cam.cy) == (960.0, 540.0)
    assert PinholeCamera.from_fov(1000, 500, vfov_deg=90.0).fx == pytest.approx(250.0)
    diag = PinholeCamera.from_fov(300, 400, dfov_deg=90.0)
    assert diag.fx == pytest.approx(250.0)
    with pytest.raises(ConfigError, match="exactly one"):
        PinholeCamera.from_fov(10, 10, hfov_deg=50, vfov_deg=40)

    mini = PinholeCamera.dji_mini_2()
    assert (mini.width, mini.height) == (3840, 2160)
    # 83 deg diagonal over a 4:3 sensor -> HFOV 70.6 deg over the 3840 px width.
    hfov = 2 * math.degrees(math.atan(1920 / mini.fx))
    assert hfov == pytest.approx(70.6, abs=0.1)
    assert mini.fx == pytest.approx(2712.7, abs=0.1)
    hd = PinholeCamera.dji_mini_2(1920, 1080)
    assert hd.fx == pytest.approx(mini.fx / 2) and (hd.cx, hd.cy) == (960.0, 540.0)
    with pytest.raises(ConfigError, match="aspect ratio"):
        mini.scaled(1440, 1080)


def test_calibration_file_json_yaml_and_opencv(tmp_path) -> None:
    k = [[2700.0, 0.0, 1910.0], [0.0, 2690.0, 1085.0], [0.0, 0.0, 1.0]]
    dist = [0.1, -0.2, 0.001, 0.002, 0.05]
    (tmp_path / "cam.json").write_text(
        json.dumps(
            {"image_width": 3840, "image_height": 2160, "camera_matrix": k, "dist_coeffs": dist}
        )
    )
    (tmp_path / "cam.yaml").write_text(
        "image_width: 3840\nimage_height: 2160\n"
        f"camera_matrix: {k}\ndistortion_coefficients: {dist}\n"
    )
    fs = cv2.FileStorage(str(tmp_path / "cam.yml"), cv2.FILE_STORAGE_WRITE)
    fs.write("image_width", 3840)
    fs.write("image_height", 2160)
    fs.write("camera_matrix", np.array(k))
    fs.write("distortion_coefficients", np.array(dist).reshape(1, 5))
    fs.release()
    for name in ("cam.json", "cam.yaml", "cam.yml"):
        cam = PinholeCamera.from_calibration_file(tmp_path / name)
        assert (cam.fx, cam.fy, cam.cx, cam.cy) == (2700.0, 2690.0, 1910.0, 1085.0), name
        assert (cam.width, cam.height) == (3840, 2160)
        assert cam.dist == pytest.approx(tuple(dist))
    (tmp_path / "bad.json").write_text(json.dumps({"image_width": 10, "image_height": 10}))
    with pytest.raises(DataError, match=r"bad\.json lacks 'camera_matrix'"):
        PinholeCamera.from_calibration_file(tmp_path / "bad.json")
    with pytest.raises(DataError, match="does not exist"):
        PinholeCamera.from_calibration_file(tmp_path / "missing.json")


def test_undistortion_inverts_projection() -> None:
    cam = PinholeCamera(
        1000.0, 1000.0, 960.0, 540.0, 1920, 1080, dist=(-0.3, 0.1, 0.001, -0.001, 0.0)
    )
    normalized = np.array([[0.8, 0.45], [0.1, -0.2], [-0.7, 0.3]])
    pixels = cam.project_normalized(normalized)
    assert not np.allclose(pixels, normalized * 1000 + [960, 540], atol=1.0)  # distortion is strong
    assert np.allclose(cam.normalized(pixels), normalized, atol=1e-6)


def test_nadir_hand_computed() -> None:
    pose = CameraPose(altitude_m=100.0, pitch_deg=-90.0, yaw_deg=0.0)
    pts = np.array([[960, 540], [1960, 540], [960, 40], [460, 1040]])
    g = map_to_ground(pts, CAM, pose)
    # 100 m up, f = 1000 px: 10 cm per pixel; image top = north, right = east.
    assert np.allclose(g.east, [0, 100, 0, -50], atol=1e-9)
    assert np.allclose(g.north, [0, 0, 50, -50], atol=1e-9)
    assert g.n_above_horizon == 0 and g.valid.all()
    # Heading east: image top points east, image right points south.
    g = map_to_ground(pts, CAM, CameraPose(100.0, -90.0, 90.0))
    assert np.allclose(g.east, [0, 0, 50, -50], atol=1e-9)
    assert np.allclose(g.north, [0, -100, 0, 50], atol=1e-9)
    # Mapping onto a plane 1.7 m up (heads) shortens the rays in proportion.
    g = map_to_ground(pts, CAM, pose, target_height_m=1.7)
    assert g.east[1] == pytest.approx(98.3)


def test_oblique_hand_computed() -> None:
    pose = CameraPose(altitude_m=100.0, pitch_deg=-45.0, yaw_deg=0.0)
    t15 = 1000 * math.tan(math.radians(15))
    pts = np.array([[960, 540], [960, 540 - t15], [960, 540 + t15], [1960, 540]])
    g = map_to_ground(pts, CAM, pose)
    # Centre ray 45 deg down -> 100 m north. 15 deg above it -> 30 deg down -> 100 / tan 30.
    # 15 deg below -> 60 deg down -> 100 / tan 60.
    assert g.north[:3] == pytest.approx(
        [100.0, 100 / math.tan(math.radians(30)), 100 / math.tan(math.radians(60))]
    )
    assert np.allclose(g.east[:3], 0, atol=1e-9)
    # Right edge of the centre row: ray (1, cos45, -sin45) -> 100 / sin45 along; east = that.
    assert g.east[3] == pytest.approx(100 * math.sqrt(2)) and g.north[3] == pytest.approx(100.0)
    # Yaw 180 mirrors: the look direction is south, image right is west.
    g = map_to_ground(pts, CAM, CameraPose(100.0, -45.0, 180.0))
    assert g.north[0] == pytest.approx(-100.0) and g.east[3] == pytest.approx(-100 * math.sqrt(2))


def test_points_above_horizon_are_nan_and_counted() -> None:
    pose = CameraPose(altitude_m=50.0, pitch_deg=-10.0, yaw_deg=0.0)
    # Rows above 540 - 1000 tan(10 deg) = 363.7 look above the horizon.
    pts = np.array([[960, 300], [960, 360], [960, 400], [960, 1000]])
    g = map_to_ground(pts, CAM, pose)
    assert g.n_above_horizon == 2
    assert np.isnan(g.east[:2]).all() and np.isnan(g.north[:2]).all()
    assert np.isfinite(g.north[2:]).all() and (g.north[2:] > 0).all()
    assert list(g.valid) == [False, False, True, True]


def test_ground_to_pixel_round_trip_with_distortion() -> None:
    cam = PinholeCamera(
        1200.0, 1180.0, 950.0, 530.0, 1920, 1080, dist=(-0.12, 0.03, 0.0005, 0.0, 0.0)
    )
    pose = CameraPose(60.0, -55.0, 37.0, lat=50.0, lon=20.0)
    pts = np.array([[100.0, 200.0], [1800.0, 1000.0], [960.0, 540.0], [30.0, 1050.0]])
    g = map_to_ground(pts, cam, pose)
    assert np.allclose(ground_to_pixel(g.east, g.north, cam, pose), pts, atol=1e-3)
    # Latitude / longitude come from the drone's GPS position.
    lat, lon = enu_to_latlon(g.east, g.north, 50.0, 20.0)
    assert np.allclose(g.lat, lat) and np.allclose(g.lon, lon)


def test_bad_altitude_raises() -> None:
    with pytest.raises(ConfigError, match="not above the mapped plane"):
        map_to_ground(np.array([[1.0, 1.0]]), CAM, CameraPose(altitude_m=-2.0))


def test_local_latlon_hand_computed_and_round_trip() -> None:
    m, n = radii_of_curvature(0.0)
    assert m == pytest.approx(6335439.3, abs=1.0) and n == pytest.approx(6378137.0)
    lat, lon = enu_to_latlon(np.array([0.0, 1000.0]), np.array([1000.0, 0.0]), 0.0, 10.0)
    assert lat[0] == pytest.approx(math.degrees(1000 / m)) and lon[0] == 10.0
    assert lon[1] == pytest.approx(10.0 + math.degrees(1000 / n)) and lat[1] == 0.0
    # At 60 deg N a degree of longitude is about half as long.
    _, lon60 = enu_to_latlon(np.array([1000.0]), np.array([0.0]), 60.0, 0.0)
    assert lon60[0] == pytest.approx(2 * math.degrees(1000 / radii_of_curvature(60.0)[1]), rel=1e-9)
    e, nn = np.array([-250.0, 3.0, 120.0]), np.array([40.0, -300.0, 0.5])
    lat, lon = enu_to_latlon(e, nn, 50.06, 19.94)
    e2, n2 = latlon_to_enu(lat, lon, 50.06, 19.94)
    assert np.allclose(e2, e, atol=1e-6) and np.allclose(n2, nn, atol=1e-6)


def test_camera_from_config(tmp_path) -> None:
    from dotloc.video.camera import camera_from_config

    assert camera_from_config({}) == PinholeCamera.dji_mini_2()
    assert camera_from_config({"preset": "dji_mini_2", "width": 1920, "height": 1080}).fx == (
        pytest.approx(PinholeCamera.dji_mini_2().fx / 2)
    )
    cam = camera_from_config({"fx": 900, "width": 1280, "height": 720, "dist": [0.1, 0, 0, 0]})
    assert (cam.fy, cam.cx, cam.cy, cam.dist) == (900.0, 640.0, 360.0, (0.1, 0.0, 0.0, 0.0))
    assert camera_from_config({"hfov_deg": 90, "width": 200, "height": 100}).fx == pytest.approx(
        100
    )
    path = tmp_path / "c.json"
    path.write_text(
        json.dumps({"image_width": 4, "image_height": 2, "camera_matrix": np.eye(3).tolist()})
    )
    assert camera_from_config({"calibration_file": str(path), "fx": 5}).width == 4
    with pytest.raises(ConfigError, match="preset 'gopro'"):
        camera_from_config({"preset": "gopro"})
    with pytest.raises(ConfigError, match="needs width"):
        camera_from_config({"fx": 900, "height": 720})
