"""Gaussian targets and point extraction against hand-computed cases."""

from __future__ import annotations

import math

import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.point_extraction import extract_points, find_peaks
from dotloc.targets import gaussian_targets, point_cells

E1, E2 = math.exp(-2.0), math.exp(-4.0)  # sigma 0.5: edge and corner of the 3x3 kernel


def test_single_point_draws_a_3x3_gaussian_at_its_cell() -> None:
    # image 40x20 -> mask 10x5 (f=4); point (13.9, 9.0) -> cell (int(3.475), int(2.25)) = (3, 2)
    t = gaussian_targets([torch.tensor([[13.9, 9.0]])], image_size=(40, 20), mask_size=(10, 5))
    assert t.shape == (1, 1, 5, 10)
    expected = torch.zeros(5, 10)
    expected[1:4, 2:5] = torch.tensor([[E2, E1, E2], [E1, 1.0, E1], [E2, E1, E2]])
    torch.testing.assert_close(t[0, 0], expected)


def test_overlapping_gaussians_combine_by_maximum_and_clip_at_borders() -> None:
    pts = torch.tensor([[0.0, 0.0], [4.0, 0.0], [39.9, 19.9], [40.0, 20.0]])  # last one clipped in
    t = gaussian_targets([pts], image_size=(40, 20), mask_size=(10, 5))[0, 0]
    assert t[0, 0] == 1.0 and t[0, 1] == 1.0  # two neighbouring peaks, max not sum
    assert t[1, 0].item() == pytest.approx(E1)  # max(E1 from (0,0), E2 from (1,0)) = E1
    assert t[4, 9] == 1.0
    assert t.max() == 1.0


def test_batch_with_empty_images_and_many_points() -> None:
    g = torch.Generator().manual_seed(0)
    many = torch.rand(1500, 2, generator=g) * torch.tensor([3840.0, 2176.0])
    t = gaussian_targets([many, torch.zeros(0, 2)], image_size=(3840, 2176), mask_size=(960, 544))
    assert t.shape == (2, 1, 544, 960)
    assert t[1].sum() == 0
    cells = point_cells(many, (3840, 2176), (960, 544))
    assert torch.all(t[0, 0, cells[:, 1], cells[:, 0]] == 1.0)
    assert int((t[0, 0] == 1).sum()) == len({tuple(c) for c in cells.tolist()})


def test_per_point_sigma() -> None:
    t = gaussian_targets(
        [torch.tensor([[2.0, 2.0], [8.0, 2.0]])], (10, 5), (10, 5), sigma=[torch.tensor([0.5, 1.0])]
    )[0, 0]
    assert t[2, 3].item() == pytest.approx(math.exp(-2.0))
    assert t[2, 9].item() == pytest.approx(math.exp(-0.5))


def make_logits(h: int, w: int, peaks: dict[tuple[int, int], float]) -> torch.Tensor:
    logits = torch.full((1, 1, h, w), -10.0)
    for (row, col), value in peaks.items():
        logits[0, 0, row, col] = value
    return logits


def test_extract_points_maps_cells_to_pixels_times_factor() -> None:
    logits = make_logits(6, 8, {(1, 2): 2.0, (4, 6): 0.0, (4, 1): -2.0})
    (points,) = extract_points(logits, factor=4, threshold=0.2)
    # sigmoid(-2) = 0.119 < 0.2 is dropped; (row 1, col 2) -> (8, 4); (4, 6) -> (24, 16)
    got = torch.tensor(sorted(points.tolist()))
    expected = torch.tensor([[8.0, 4.0, torch.sigmoid(torch.tensor(2.0)).item()], [24.0, 16.0, 0.5]])
    torch.testing.assert_close(got, expected)


def test_extract_points_keeps_only_local_maxima() -> None:
    logits = make_logits(5, 5, {(2, 2): 3.0, (2, 3): 2.0, (0, 0): 1.0})
    (points,) = extract_points(logits, factor=1)
    assert sorted(points[:, :2].tolist()) == [[0.0, 0.0], [2.0, 2.0]]


def test_extract_points_threshold_kernel_and_batch() -> None:
    logits = torch.cat([make_logits(5, 5, {(2, 2): 3.0, (2, 4): 2.0}), make_logits(5, 5, {})])
    with_3 = extract_points(logits, factor=1, kernel=3)
    with_5 = extract_points(logits, factor=1, kernel=5)
    assert [len(p) for p in with_3] == [2, 0]
    assert [len(p) for p in with_5] == [1, 0]
    assert len(extract_points(logits, factor=1, threshold=0.96)[0]) == 0


def test_mse_readout_divides_by_500() -> None:
    out = torch.zeros(1, 1, 3, 3)
    out[0, 0, 1, 1] = 400.0  # 400 / 500 = 0.8
    (points,) = extract_points(out, factor=2, readout="mse")
    assert points.tolist() == [[2.0, 2.0, pytest.approx(0.8)]]


def test_cell_centre_offset_and_refinement() -> None:
    scores = torch.full((1, 1, 5, 5), 0.0)
    scores[0, 0, 2, 2] = 1.0
    scores[0, 0, 2, 3] = 0.5  # peak leans right
    logits = torch.logit(scores.clamp(1e-6, 1 - 1e-6))
    (centre,) = extract_points(logits, factor=4, offset="center")
    assert centre[0, :2].tolist() == [pytest.approx(9.5), pytest.approx(9.5)]
    (quad,) = extract_points(logits, factor=4, refine="quadratic")
    # parabola through the log scores (-1, log 1e-6), (0, 0), (1, log 0.5) [the zero is clamped
    # to 1e-6]: vertex at 0.5 * (l- - l+) / (l- - 2 * 0 + l+)
    lm, lp = math.log(1e-6), math.log(0.5)
    assert quad[0, 0].item() == pytest.approx(4 * (2 + 0.5 * (lm - lp) / (lm + lp)), abs=1e-3)
    assert quad[0, 1].item() == pytest.approx(8.0, abs=1e-4)
    (soft,) = extract_points(logits, factor=4, refine="softargmax")
    assert soft[0, 0].item() == pytest.approx(4 * (2 + 0.5 / 1.5), abs=1e-3)


def test_bad_extraction_options() -> None:
    logits = torch.zeros(1, 1, 3, 3)
    with pytest.raises(ConfigError, match="odd"):
        find_peaks(logits, kernel=4)
    with pytest.raises(ConfigError, match="readout"):
        extract_points(logits, readout="softmax")
    with pytest.raises(ConfigError, match="refinement"):
        extract_points(logits, refine="cubic")
