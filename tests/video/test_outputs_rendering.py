"""CSV / GeoJSON writers and the drawing of frames, mini-maps and density heatmaps."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.tracking.tracker import Track
from dotloc.video.outputs import (
    COLUMNS,
    MappedPoint,
    PointStreamWriter,
    read_points_csv,
    write_points_csv,
    write_points_geojson,
)
from dotloc.video.rendering import annotate_frame, density_grid, draw_minimap, save_density_heatmap

POINTS = [
    MappedPoint(0, 3, 10.5, 20.25, 1.5, -2.0, 50.06, 19.94, 0.9, 0.0, "down"),
    MappedPoint(1, -1, 11.0, 21.0, confidence=0.5, time_s=0.04),  # not mappable: NaNs
]


def _same(a: MappedPoint, b: MappedPoint) -> bool:
    return all(
        (isinstance(x, float) and math.isnan(x) and math.isnan(y)) or x == y
        for x, y in zip(a.__dict__.values(), b.__dict__.values(), strict=True)
    )


def test_csv_round_trip(tmp_path) -> None:
    path = write_points_csv(POINTS, tmp_path / "out" / "points.csv")
    header = path.read_text().splitlines()[0].split(",")
    assert header[:9] == [
        "frame",
        "track_id",
        "x_px",
        "y_px",
        "east_m",
        "north_m",
        "lat",
        "lon",
        "confidence",
    ]
    assert tuple(header) == COLUMNS
    back = read_points_csv(path)
    assert len(back) == 2 and all(_same(a, b) for a, b in zip(POINTS, back, strict=True))
    assert ",,,," in path.read_text().splitlines()[2]  # unknowns are empty cells
    path.write_text("frame,track_id\n1,2\n")
    with pytest.raises(DataError, match="lacks column"):
        read_points_csv(path)


def test_geojson_points_in_lon_lat_order_and_unlocated_kept(tmp_path) -> None:
    path = write_points_geojson(POINTS, tmp_path / "points.geojson")
    data = json.loads(path.read_text())
    assert data["type"] == "FeatureCollection" and len(data["features"]) == 2
    first, second = data["features"]
    assert first["geometry"] == {"type": "Point", "coordinates": [19.94, 50.06]}
    assert first["properties"]["track_id"] == 3 and first["properties"]["direction"] == "down"
    assert second["geometry"] is None and second["properties"]["east_m"] is None


def test_stream_writer_matches_batch_writers(tmp_path) -> None:
    with PointStreamWriter(tmp_path / "s.csv", tmp_path / "s.geojson") as writer:
        writer.write(POINTS[:1])
        writer.write([])
        writer.write(POINTS[1:])
    assert writer.count == 2
    assert all(
        _same(a, b) for a, b in zip(read_points_csv(tmp_path / "s.csv"), POINTS, strict=True)
    )
    write_points_geojson(POINTS, tmp_path / "b.geojson")
    assert json.loads((tmp_path / "s.geojson").read_text()) == json.loads(
        (tmp_path / "b.geojson").read_text()
    )


def test_annotate_frame_draws_line_dots_counts_tails_and_minimap() -> None:
    frame = np.full((240, 320, 3), 90, np.uint8)
    track = Track(
        id=4, x=200, y=200, confidence=1.0, confirmed=True, history=[(200, 150), (200, 200)]
    )
    out = annotate_frame(
        frame,
        np.array([[250.0, 60.0, 0.9]]),
        [track],
        line_y=120,
        counts={"down": 3, "up": 1},
        minimap={
            "mapped": np.array([[0.0, 0.0], [10.0, 5.0]]),
            "drone": (0.0, 0.0),
            "heading_deg": 0.0,
        },
    )
    assert out.shape == frame.shape and out.dtype == np.uint8
    assert (frame == 90).all(), "the input frame must not be modified"
    assert (out[120, 100:320] == 255).all()  # white line across the frame (right of the mini-map)
    assert tuple(out[60, 250]) == (0, 0, 255)  # red dot on the detection
    assert not (out[170, 199:202] == 90).all()  # the tail
    corner = out[:72, :72]
    assert (corner != 90).any() and (corner[..., 2] > 200).any()  # mini-map with red map points
    assert (out[5:30, 200:320] != 90).any()  # running counts, top right
    with pytest.raises(ConfigError, match="BGR uint8"):
        annotate_frame(np.zeros((4, 4, 3), np.float32), None)


def test_minimap_places_points_north_up() -> None:
    image = np.zeros((300, 300, 3), np.uint8)
    draw_minimap(image, np.array([[0.0, 0.0], [0.0, 100.0], [100.0, 0.0]]), size_frac=1.0)
    reds = np.argwhere((image[..., 2] > 200) & (image[..., 1] < 80))
    # North (0, 100) is at the top, east (100, 0) at the right, (0, 0) bottom left.
    top = reds[reds[:, 0].argmin()]
    right = reds[reds[:, 1].argmax()]
    assert top[0] < 100 and top[1] < 100
    assert right[1] > 200 and right[0] > 200


def test_density_grid_conserves_people_and_finds_the_crowd(tmp_path) -> None:
    rng = np.random.default_rng(0)
    east = np.concatenate([rng.normal(10, 1.0, 300), rng.uniform(-20, 40, 50), [np.nan]])
    north = np.concatenate([rng.normal(-5, 1.0, 300), rng.uniform(-30, 30, 50), [np.nan]])
    grid = density_grid(east, north, cell_m=0.5, sigma_m=1.0)
    assert grid.n_points == 350 and grid.n_skipped == 1
    assert grid.density.sum() * 0.5**2 == pytest.approx(350, rel=1e-3)
    row, col = np.unravel_index(grid.density.argmax(), grid.density.shape)
    e0, _, n0, _ = grid.extent
    assert e0 + (col + 0.5) * 0.5 == pytest.approx(10, abs=1.0)
    assert n0 + (row + 0.5) * 0.5 == pytest.approx(-5, abs=1.0)
    path = tmp_path / "density.png"
    save_density_heatmap(east, north, path, cell_m=0.5, sigma_m=1.0)
    png = cv2.imread(str(path))
    assert png is not None and png.shape[0] > 100 and png.std() > 5
