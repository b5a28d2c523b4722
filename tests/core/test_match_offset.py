"""loss.match_offset: L_obj matches a peak at a head's own target cell (f = 4) only with center."""

from __future__ import annotations

import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.losses.pdl import PDLLoss, resolve_match_offset


def _terms_with_peak_at_target_cell(match_offset: str) -> tuple[float, float]:
    """L_obj for one head at (6.7, 9.6) and one confident peak at its target cell
    floor(x / 4) = (col 1, row 2), whose corner (4, 8) is 3.1 px away (beyond the 2.5 px radius)
    and whose centre (6, 10) is 0.8 px away."""
    loss = PDLLoss(factor=4, match_offset=match_offset)
    logits = torch.full((1, 1, 6, 6), -8.0)
    logits[0, 0, 2, 1] = 8.0
    obj, reg = loss.point_terms(logits, [torch.tensor([[6.7, 9.6]])], threshold=0.2)
    return float(obj), float(reg)


def test_center_matches_the_head_own_cell_and_corner_does_not() -> None:
    (obj_corner, reg_corner) = _terms_with_peak_at_target_cell("corner")
    (obj_center, reg_center) = _terms_with_peak_at_target_cell("center")
    # corner: unmatched, so the confident peak (logit 8) is pushed down: BCE(8, 0) ~ 8
    assert obj_corner == pytest.approx(8.0, abs=0.01) and reg_corner == pytest.approx(1.0)
    # center: matched at 0.8 px, kept (BCE(8, 1) ~ 0), regression 1 - sigmoid(2.5 - 0.8)
    d = ((6.7 - 6.0) ** 2 + (9.6 - 10.0) ** 2) ** 0.5
    assert obj_center < 0.01
    assert reg_center == pytest.approx(1.0 - float(torch.sigmoid(torch.tensor(2.5 - d))), abs=1e-5)


def test_resolution() -> None:
    assert resolve_match_offset(None, None, 4) == 0.0  # the authors'
    assert resolve_match_offset("corner", None, 4) == 0.0
    assert resolve_match_offset("center", None, 4) == 2.0 and resolve_match_offset("center", None, 2) == 1.0
    assert resolve_match_offset(None, 1.5, 4) == 1.5
    with pytest.raises(ConfigError, match="one of the two"):
        resolve_match_offset("center", 1.0, 4)
    with pytest.raises(ConfigError, match="match_offset='middle'"):
        PDLLoss(match_offset="middle")
