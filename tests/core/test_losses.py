"""PDL and MSE losses against hand-computed values."""

from __future__ import annotations

import math

import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.losses import MSELoss, PDLLoss, build_loss, penalty_reduced_focal_loss, warmup_threshold


def sig(x: float) -> float:
    return 1 / (1 + math.exp(-x))


def bce(logit: float, label: float) -> float:
    p = sig(logit)
    return -(label * math.log(p) + (1 - label) * math.log(1 - p))


def test_focal_loss_hand_computed() -> None:
    logits = torch.tensor([[[[0.0, 1.0], [-1.0, 2.0]]]])
    target = torch.tensor([[[[1.0, 0.5], [0.0, 0.0]]]])
    p = [sig(0.0), sig(1.0), sig(-1.0), sig(2.0)]
    pos = math.log(p[0]) * (1 - p[0]) ** 2
    neg = (
        math.log(1 - p[1]) * p[1] ** 2 * 0.5**4
        + math.log(1 - p[2]) * p[2] ** 2
        + math.log(1 - p[3]) * p[3] ** 2
    )
    assert penalty_reduced_focal_loss(logits, target).item() == pytest.approx(-(pos + neg) / 1, rel=1e-5)


def test_focal_loss_without_positives_is_the_negative_term() -> None:
    logits = torch.tensor([[[[0.0, 1.0]]]])
    target = torch.zeros(1, 1, 1, 2)
    expected = -(math.log(0.5) * 0.25 + math.log(1 - sig(1.0)) * sig(1.0) ** 2)
    assert penalty_reduced_focal_loss(logits, target).item() == pytest.approx(expected, rel=1e-5)


def test_warmup_threshold() -> None:
    assert warmup_threshold(0) == pytest.approx(0.1)
    assert warmup_threshold(1) == pytest.approx(0.14)
    assert warmup_threshold(2) == pytest.approx(0.18)
    assert warmup_threshold(3) == pytest.approx(0.2)
    assert warmup_threshold(50) == pytest.approx(0.2)


def two_gt_three_predictions() -> tuple[torch.Tensor, list[torch.Tensor]]:
    """GT at (2, 2) and (6, 5); predictions (factor 1) at
    A (x=2, y=3) logit 2: distance 1 to GT0, score sigmoid(1.5) -> matched to GT0;
    B (x=4, y=2) logit 1: distance 2 to GT0 (score sigmoid(0.5)), but GT0 is taken by A -> unmatched;
    C (x=6, y=7) logit 0: distance 2 to GT1, score sigmoid(0.5) -> matched to GT1.
    """
    logits = torch.full((1, 1, 8, 8), -10.0)
    logits[0, 0, 3, 2] = 2.0
    logits[0, 0, 2, 4] = 1.0
    logits[0, 0, 7, 6] = 0.0
    return logits, [torch.tensor([[2.0, 2.0], [6.0, 5.0]])]


def test_pdl_point_terms_hand_computed() -> None:
    logits, gt = two_gt_three_predictions()
    obj, reg = PDLLoss(factor=1).point_terms(logits, gt, threshold=0.1)
    expected_obj = (bce(2.0, 1) + bce(1.0, 0) + bce(0.0, 1)) / 3
    expected_reg = ((1 - sig(1.5)) + 1.0 + (1 - sig(0.5))) / 3
    assert obj.item() == pytest.approx(expected_obj, rel=1e-5)  # 0.711112
    assert reg.item() == pytest.approx(expected_reg, rel=1e-5)  # 0.519989


def test_pdl_threshold_excludes_weak_peaks() -> None:
    logits, gt = two_gt_three_predictions()
    # at threshold 0.6, C (sigmoid 0 = 0.5) is no longer a prediction
    obj, reg = PDLLoss(factor=1).point_terms(logits, gt, threshold=0.6)
    assert obj.item() == pytest.approx((bce(2.0, 1) + bce(1.0, 0)) / 2, rel=1e-5)
    assert reg.item() == pytest.approx(((1 - sig(1.5)) + 1.0) / 2, rel=1e-5)


def test_pdl_empty_predictions_or_ground_truth_add_one() -> None:
    logits, gt = two_gt_three_predictions()
    batch = torch.cat([logits, torch.full((1, 1, 8, 8), -10.0), logits])
    points = [gt[0], gt[0], torch.zeros(0, 2)]  # image 1: no predictions, image 2: no GT
    obj, reg = PDLLoss(factor=1).point_terms(batch, points, threshold=0.1)
    assert obj.item() == pytest.approx((0.711112 + 1 + 1) / 3, rel=1e-5)
    assert reg.item() == pytest.approx((0.519989 + 1 + 1) / 3, rel=1e-5)


def test_pdl_uses_image_pixels_through_factor() -> None:
    logits, gt = two_gt_three_predictions()
    scaled_gt = [gt[0] * 4]  # same geometry at factor 4: distances x4 -> nothing within 2.5 px
    obj, reg = PDLLoss(factor=4).point_terms(logits, scaled_gt, threshold=0.1)
    assert reg.item() == pytest.approx(1.0)
    assert obj.item() == pytest.approx((bce(2.0, 0) + bce(1.0, 0) + bce(0.0, 0)) / 3, rel=1e-5)


def test_pdl_total_combines_terms_and_heads() -> None:
    logits, gt = two_gt_three_predictions()
    from dotloc.targets import gaussian_targets

    target = gaussian_targets(gt, (8, 8), (8, 8))
    aux1, aux2 = torch.randn(1, 1, 8, 8), torch.randn(1, 1, 8, 8)
    out = PDLLoss(factor=1)([logits, aux1, aux2], target, gt, epoch=0)
    neg = penalty_reduced_focal_loss(logits, target)
    expected = (
        0.25 * neg + out["obj"] + 2 * out["reg"]
        + 0.5 * penalty_reduced_focal_loss(aux1, target)
        + 0.25 * penalty_reduced_focal_loss(aux2, target)
    )
    assert out["loss"].item() == pytest.approx(expected.item(), rel=1e-5)
    assert out["obj"].item() == pytest.approx(0.711112, rel=1e-5)


def test_pdl_objectness_gradient_flows_to_peak_logits() -> None:
    logits, gt = two_gt_three_predictions()
    logits.requires_grad_(True)
    obj, reg = PDLLoss(factor=1).point_terms(logits, gt, threshold=0.1)
    obj.backward()
    assert logits.grad[0, 0, 2, 4] > 0  # unmatched B is pushed down
    assert logits.grad[0, 0, 3, 2] < 0  # matched A is pushed up
    assert not reg.requires_grad  # as in the authors' code: argwhere coordinates, no gradient


def test_mse_loss_hand_computed() -> None:
    target = torch.tensor([[[[1.0, 0.0]]]])
    outs = [torch.tensor([[[[400.0, 10.0]]]]), torch.tensor([[[[500.0, 0.0]]]]), torch.zeros(1, 1, 1, 2)]
    out = MSELoss()(outs, target)
    head0 = ((400 - 500) ** 2 + 10**2) / 2
    head2 = (500**2) / 2
    assert out["loss"].item() == pytest.approx(head0 + 0.5 * 0 + 0.25 * head2)


def test_build_loss() -> None:
    assert isinstance(build_loss("pdl", factor=4), PDLLoss)
    assert isinstance(build_loss("mse", factor=4), MSELoss)
    with pytest.raises(ConfigError, match="choose one of pdl, mse"):
        build_loss("l1", factor=4)


def test_losses_are_built_through_their_registry(monkeypatch) -> None:
    """build_loss dispatches on LOSSES (no if-chain): a registered class is built with the
    common arguments (factor, subpixel) and its options."""
    from dotloc.losses import registry

    class Counting(torch.nn.Module):
        readout = "sigmoid"

        def __init__(self, factor: int, subpixel: bool, scale: float = 1.0) -> None:
            super().__init__()
            self.factor, self.subpixel, self.scale = factor, subpixel, scale

        @staticmethod
        def network_options(**options) -> dict:
            return {"n_heads": 1}

    monkeypatch.setitem(registry.LOSSES, "counting", Counting)
    loss = build_loss("counting", factor=8, subpixel=True, scale=2.0)
    assert (loss.factor, loss.subpixel, loss.scale) == (8, True, 2.0)
    assert registry.loss_network_options("counting") == {"n_heads": 1}
    pdl = build_loss("pdl", factor=2, subpixel=True, w_neg=0.5)
    assert pdl.factor == 2 and pdl.subpixel is True and pdl.w_neg == 0.5


def test_each_loss_says_its_readout_and_what_it_needs_of_the_network() -> None:
    from dotloc.losses import READOUT, loss_network_options, loss_readout

    assert READOUT == {"pdl": "sigmoid", "mse": "mse"} and loss_readout("mse") == "mse"
    assert loss_network_options("pdl", offset_weight=1.0) == {"offset_head": True}
    assert loss_network_options("pdl", offset_weight=0.0) == {} == loss_network_options("mse", scale=500.0)
    with pytest.raises(ConfigError, match="Unknown loss 'l1'; choose one of pdl, mse"):
        loss_readout("l1")
