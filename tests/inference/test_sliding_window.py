"""Sliding-window geometry and the seam merge: every point counted exactly once."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from dotloc.errors import ConfigError
from dotloc.inference import merge_tile_points, predict_points, tile_grid
from dotloc.inference.sliding_window import overlap_pixels
from tests.conftest import dot_image, expected_points, sorted_xy


def test_paper_4k_grid_is_sixteen_960x540_tiles() -> None:
    tiles = tile_grid(3840, 2160, (4, 4), align=4)
    assert len(tiles) == 16
    assert {(t.width, t.height) for t in tiles} == {(960, 540)}
    assert [(t.x0, t.y0) for t in tiles[:5]] == [(0, 0), (960, 0), (1920, 0), (2880, 0), (0, 540)]


def test_tiles_are_columns_then_rows() -> None:
    tiles = tile_grid(400, 300, (4, 2))
    assert len(tiles) == 8
    assert {t.width for t in tiles} == {100} and {t.height for t in tiles} == {150}


def probe_coordinates(length: int, seams: list[float]) -> np.ndarray:
    """Every 7th coordinate, and those at and next to each finite seam and the border."""
    near = {int(c) + d for c in [*seams, 0, length] if math.isfinite(c) for d in (-1, 0, 1)}
    return np.array(sorted(near | set(range(0, length, 7))), np.float32)


@pytest.mark.parametrize(
    ("width", "height", "tiles", "overlap", "align"),
    [
        (3840, 2160, 4, 0, 4),
        (3840, 2160, 4, 64, 4),
        (1920, 1080, 2, 0.1, 2),
        (1001, 603, (3, 5), 17, 4),
        (250, 130, 3, 0.3, 1),
    ],
)
def test_cores_partition_the_frame_and_windows_hold_their_cores(
    width, height, tiles, overlap, align
) -> None:
    grid = tile_grid(width, height, tiles, overlap, align)
    # Pixels every 7 px plus those next to each seam and the border (and one beyond it).
    xs = probe_coordinates(width, [c for t in grid for c in (t.core_x0, t.core_x1)])
    ys = probe_coordinates(height, [c for t in grid for c in (t.core_y0, t.core_y1)])
    gx, gy = np.meshgrid(xs, ys)
    pixels = torch.tensor(np.stack([gx.ravel(), gy.ravel()], 1), dtype=torch.float32)
    owners = np.zeros(len(pixels), np.int32)
    for tile in grid:
        owners += tile.in_core(pixels).numpy()
        assert 0 <= tile.x0 < tile.x1 <= width and 0 <= tile.y0 < tile.y1 <= height
        assert tile.x0 % align == 0 and tile.y0 % align == 0
        assert tile.x0 <= max(tile.core_x0, 0) and min(tile.core_x1, width) <= tile.x1
        assert tile.y0 <= max(tile.core_y0, 0) and min(tile.core_y1, height) <= tile.y1
    assert (owners == 1).all()
    assert len({(t.width, t.height) for t in grid}) == 1  # one shape: batches and fixed-size ONNX


@settings(max_examples=150, deadline=None)
@given(
    length=st.integers(1, 5000),
    n=st.integers(1, 8),
    align=st.sampled_from([1, 2, 4, 8]),
    overlap=st.one_of(st.integers(0, 400), st.floats(0, 0.95)),
)
def test_tiling_of_one_axis_holds_for_any_geometry(length, n, align, overlap) -> None:
    try:
        grid = tile_grid(length, align, (n, 1), overlap, align)
    except ConfigError as err:
        # refused only for too many tiles, or an overlap as wide as a tile
        assert length < n * align or (n > 1 and "not smaller" in str(err))
        return
    assert len(grid) == n
    o = overlap_pixels(overlap, max(min(t.core_x1, length) - max(t.core_x0, 0) for t in grid))
    assert len({t.width for t in grid}) == 1
    for k, t in enumerate(grid):
        lo, hi = max(t.core_x0, 0), min(t.core_x1, length)
        assert lo < hi and t.x0 % align == 0 and 0 <= t.x0 <= lo and hi <= t.x1 <= length
        if k > 0:
            assert t.core_x0 == grid[k - 1].core_x1  # cores touch: no gap, no double cover
            assert t.x0 == 0 or lo - t.x0 >= math.ceil(o / 2)
        if k < n - 1:
            assert t.x1 == length or t.x1 - hi >= math.ceil(o / 2)
    assert grid[0].core_x0 == -math.inf and grid[-1].core_x1 == math.inf


def test_overlap_grows_every_window_past_each_inner_seam() -> None:
    tiles = tile_grid(600, 100, (3, 1), overlap=40)
    # cores [0, 200), [200, 400), [400, 600); each window reaches >= 20 px past its seams,
    # all windows one size (240), the border ones shifted inwards
    assert [(t.x0, t.x1) for t in tiles] == [(0, 240), (180, 420), (360, 600)]
    assert [(t.core_x0, t.core_x1) for t in tiles] == [(-np.inf, 200), (200, 400), (400, np.inf)]
    # with align=4 the growth is rounded up to a multiple of 4 (20 -> 20, 10 -> 12)
    assert [(t.x0, t.x1) for t in tile_grid(600, 100, (3, 1), overlap=20, align=4)] == [
        (0, 224),
        (188, 412),
        (376, 600),
    ]


def test_overlap_fraction_and_pixels() -> None:
    assert overlap_pixels(0, 960) == 0
    assert overlap_pixels(0.25, 960) == 240
    assert overlap_pixels(32, 960) == 32
    with pytest.raises(ConfigError, match="whole number"):
        overlap_pixels(1.5, 960)
    with pytest.raises(ConfigError, match=">= 0"):
        overlap_pixels(-1, 960)
    with pytest.raises(ConfigError, match="number"):
        overlap_pixels("32", 960)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"tiles": 0}, ">= 1"),
        ({"tiles": (2, 2, 2)}, "columns, rows"),
        ({"tiles": 40}, "fewer tiles"),
        ({"tiles": 2, "overlap": 60}, "not smaller"),
    ],
)
def test_bad_tilings_are_refused(kwargs, message) -> None:
    with pytest.raises(ConfigError, match=message):
        tile_grid(100, 100, align=4, **kwargs)


def test_merge_keeps_a_seam_point_seen_by_both_tiles_once() -> None:
    left, right = tile_grid(200, 100, (2, 1), overlap=20)
    # A point exactly on the seam x = 100, and one in each half of the overlap strip:
    # each overlapping tile reports all three (in its own pixels).
    frame_points = torch.tensor([[100.0, 50.0, 0.9], [95.0, 20.0, 0.8], [104.0, 70.0, 0.7]])
    as_seen = [frame_points - torch.tensor([t.x0, t.y0, 0.0]) for t in (left, right)]
    merged = merge_tile_points(as_seen, [left, right])
    assert merged.shape == (3, 3)
    assert torch.equal(merged[merged[:, 2].argsort(descending=True)], frame_points)
    # the seam point goes to the right tile (cores are half-open), the others to their side
    assert left.in_core(frame_points).tolist() == [False, True, False]
    assert right.in_core(frame_points).tolist() == [True, False, True]


def test_merge_never_drops_points_off_the_frame_edge() -> None:
    (tile,) = tile_grid(64, 64, 1)
    outside = torch.tensor([[-0.4, 10.0, 0.5], [64.3, 63.9, 0.5]])
    assert merge_tile_points([outside], [tile]).shape == (2, 3)


@pytest.mark.parametrize("overlap", [0, 16, 0.25])
def test_sliding_window_counts_points_on_seams_and_corners_once(peak_model, overlap) -> None:
    # 2 x 2 tiles over 256 x 192: seams at x = 128 and y = 96.
    dots = [
        (128, 40),
        (127, 41),
        (124, 150),
        (132, 151),
        (128, 96),
        (60, 96),
        (60, 95),
        (200, 100),
        (5, 5),
    ]
    image = dot_image(256, 192, dots)
    (points,) = predict_points(
        peak_model, [image], strategy="sliding_window", tiles=(2, 2), overlap=overlap
    )
    np.testing.assert_array_equal(sorted_xy(points), expected_points(dots, 4))
    (full,) = predict_points(peak_model, [image], strategy="full")
    np.testing.assert_array_equal(sorted_xy(points), sorted_xy(full))


@pytest.mark.parametrize("seed", range(4))
def test_sliding_window_equals_full_frame_for_a_local_model(peak_model, seed) -> None:
    rng = np.random.default_rng(seed)
    width, height = 384, 216
    # dots at least 12 px apart on the 4-px grid, so each is its own peak
    cells = rng.choice((width // 12) * (height // 12), size=40, replace=False)
    dots = [
        (
            int(c % (width // 12)) * 12 + int(rng.integers(0, 4)),
            int(c // (width // 12)) * 12 + int(rng.integers(0, 4)),
        )
        for c in cells
    ]
    image = dot_image(width, height, dots)
    tiles = [(4, 4), (3, 2), 2][seed % 3]
    (sw,) = predict_points(
        peak_model, [image], strategy="sliding_window", tiles=tiles, overlap=[0, 24, 0.2, 8][seed]
    )
    assert len(sw) == len(dots)
    np.testing.assert_array_equal(sorted_xy(sw), expected_points(dots, 4))


def test_sliding_window_feeds_each_tile_at_native_size(peak_model) -> None:
    image = dot_image(3840, 2160, [(1000, 600)])
    (points,) = predict_points(
        peak_model, [image], strategy="sliding_window", tiles=(4, 4), batch_size=4
    )
    assert peak_model.calls == [(4, 3, 540, 960)] * 4
    np.testing.assert_array_equal(points[:, :2], [[1000.0, 600.0]])
