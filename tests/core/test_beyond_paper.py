"""Beyond the paper: sub-pixel targets and refinement, the offset head and its loss, adaptive sigmas."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

import dotloc
from dotloc.errors import ConfigError
from dotloc.losses import PDLLoss
from dotloc.losses.offset import offset_l1_loss, offset_targets
from dotloc.matching import match_within_radius
from dotloc.point_extraction import extract_points
from dotloc.targets import gaussian_targets, point_sigmas, subpixel_cells


def test_subpixel_cells_and_offsets() -> None:
    # f = 4: pixel 6.0 lies at (6 + 0.5) / 4 = 1.625 mask units -> cell 1, 0.125 right of its centre
    cells, sub = subpixel_cells(torch.tensor([[6.0, 1.5]]), (16, 16), (4, 4))
    assert cells.tolist() == [[1, 0]]
    torch.testing.assert_close(sub, torch.tensor([[0.125, 0.0]]))


def test_subpixel_target_keeps_a_positive_and_leans_towards_the_point() -> None:
    t = gaussian_targets([torch.tensor([[6.0, 5.5]])], (16, 16), (4, 4), subpixel=True)[0, 0]
    assert t[1, 1] == 1.0  # nearest cell is the positive
    assert t[1, 2] > t[1, 0]  # point lies right of the centre: the right neighbour is brighter
    expected_right = math.exp(-((1 - 0.125) ** 2) / (2 * 0.25))
    assert t[1, 2].item() == pytest.approx(expected_right, rel=1e-5)


def mean_error(points: torch.Tensor, found: torch.Tensor) -> float:
    match_pred, _ = match_within_radius(found, points, 4.0)
    keep = match_pred >= 0
    return float((found[keep, :2] - points[match_pred[keep]]).norm(dim=1).mean())


def test_refinement_on_subpixel_targets_beats_the_cell_corner() -> None:
    g = torch.Generator().manual_seed(0)
    # points on a grid (no overlapping Gaussians), random sub-pixel positions
    base = torch.stack(torch.meshgrid(torch.arange(2, 60, 6.0), torch.arange(2, 60, 6.0), indexing="xy"), -1).reshape(-1, 2)
    points = base * 4 + torch.rand(base.shape, generator=g) * 4
    size = (256, 256)
    paper = gaussian_targets([points], size, (64, 64))
    sub = gaussian_targets([points], size, (64, 64), subpixel=True)
    logit = lambda t: torch.logit(t.clamp(1e-4, 1 - 1e-4))
    (corner,) = extract_points(logit(paper), factor=4)
    (centre,) = extract_points(logit(paper), factor=4, offset="center")
    (refined,) = extract_points(logit(sub), factor=4, offset="center", refine="quadratic")
    e_corner, e_centre, e_refined = mean_error(points, corner), mean_error(points, centre), mean_error(points, refined)
    assert e_corner > 1.5  # the authors' mapping: biased by (f - 1) / 2 = 1.5 px on each axis
    assert e_centre < e_corner
    assert e_refined < 0.6 * e_centre


def test_offset_head_outputs_and_loss() -> None:
    model = dotloc.build_model("resnet18", stem="pd", factor=4, offset_head=True).eval()
    with torch.no_grad():
        out = model(torch.randn(2, 3, 64, 96))
    assert len(out) == 3 and out.offsets.shape == (2, 2, 16, 24)
    assert out.offsets.abs().max() <= 0.5
    assert "offset_head.0.weight" in model.state_dict()
    assert "offset_head.0.weight" not in dotloc.build_model("resnet18", stem="pd", factor=4).state_dict()


def test_offset_l1_hand_computed_and_extraction_uses_offsets() -> None:
    gt = [torch.tensor([[6.0, 1.5]])]  # cell (1, 0); offsets (0.125, 0.0) from its centre
    cells, _true = offset_targets(gt[0], (16, 16), (4, 4), subpixel=True)
    assert cells.tolist() == [[1, 0]]
    offsets = torch.zeros(1, 2, 4, 4)
    assert offset_l1_loss(offsets, gt, factor=4, subpixel=True).item() == pytest.approx((0.125 + 0.0) / 2)
    offsets[0, 0, 0, 1] = 0.125
    assert offset_l1_loss(offsets, gt, factor=4, subpixel=True).item() == pytest.approx(0.0)
    logits = torch.full((1, 1, 4, 4), -9.0)
    logits[0, 0, 0, 1] = 3.0
    (pts,) = extract_points(logits, factor=4, offset="center", offsets=offsets)
    torch.testing.assert_close(pts[0, :2], torch.tensor([6.0, 1.5]))


def test_pdl_offset_term_needs_the_head() -> None:
    target = torch.zeros(1, 1, 4, 4)
    with pytest.raises(ConfigError, match="offset head"):
        PDLLoss(factor=4, offset_weight=1.0)([torch.zeros(1, 1, 4, 4)], target, [torch.zeros(0, 2)])


def test_point_sigmas_by_altitude_and_density() -> None:
    pts = [torch.tensor([[0.0, 0.0], [4.0, 0.0], [100.0, 0.0]]), torch.tensor([[1.0, 1.0]])]
    alt = point_sigmas(pts, "altitude", 0.5, factor=4, altitudes=[torch.tensor([26.0, 101.0, float("nan")]), 50.0],
                       head_px_at_1m=325.5, altitude_scale=0.37, min_sigma=0.1, max_sigma=5)
    assert alt[0][0].item() == pytest.approx(0.37 * 325.5 / 26 / 4)
    assert alt[0][1].item() == pytest.approx(0.37 * 325.5 / 101 / 4)
    assert alt[0][2].item() == 0.5  # unknown altitude: the fixed sigma
    assert alt[1][0].item() == pytest.approx(0.37 * 325.5 / 50 / 4)
    dens = point_sigmas(pts, "density", 0.5, factor=4, knn=1, density_beta=1.0, min_sigma=0.0, max_sigma=100)
    assert dens[0].tolist() == pytest.approx([1.0, 1.0, 24.0])  # nearest neighbours 4, 4, 96 px
    assert dens[1].tolist() == [0.5]  # one point: fixed
    with pytest.raises(ConfigError, match="sigma_mode"):
        point_sigmas(pts, "gaussian")


def test_mosaic_keeps_each_points_altitude() -> None:
    from dotloc.data.mosaic import mosaic, with_altitude

    rng = np.random.default_rng(0)
    frames = []
    for k in range(4):
        image = np.full((40, 60, 3), k * 60, np.uint8)
        sample = {"points": np.array([[x, y] for x in range(2, 60, 5) for y in range(2, 40, 5)], np.float32), "altitude": 30.0 + k}
        frames.append((image, with_altitude(sample)))
    image, points = mosaic(frames, (60, 40), rng)
    assert points.shape[1] == 3 and len(points)
    for x, y, alt in points:  # the quadrant's grey level tells which frame the point came from
        assert alt == 30.0 + image[int(y), int(x), 0] // 60
