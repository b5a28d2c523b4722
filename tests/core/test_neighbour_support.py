"""Neighbour support: which points it keeps, by hand, and its option checks."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.neighbour_support import apply_support, check_support, supported


def test_weak_points_need_a_seed_within_the_radius() -> None:
    points = np.array([
        [0.0, 0.0, 0.5],      # a seed
        [20.0, 0.0, 0.3],     # 20 px from it: kept (at most the radius)
        [20.01, 0.0, 0.3],    # 20.01 px: not
        [0.0, 12.0, 0.25],    # kept
        [100.0, 100.0, 0.45], # isolated, below the isolated threshold: dropped
        [300.0, 0.0, 0.9],    # an isolated seed: kept
    ])
    assert supported(points, 0.5, 20.0).tolist() == [True, True, False, True, False, True]


def test_one_hop_a_supported_point_supports_nothing() -> None:
    chain = np.array([[0, 0, 0.6], [15, 0, 0.3], [30, 0, 0.3], [45, 0, 0.3]], float)
    assert supported(chain, 0.5, 16.0).tolist() == [True, True, False, False]
    # the order of the points does not matter
    assert supported(chain[::-1], 0.5, 16.0).tolist() == [False, False, True, True]


def test_no_seed_keeps_nothing_weak_and_none_keeps_everything() -> None:
    weak = torch.tensor([[0.0, 0.0, 0.3], [5.0, 0.0, 0.4]])
    assert apply_support(weak, 0.45, 20.0).shape == (0, 3)
    assert torch.equal(apply_support(weak, None, 20.0), weak)
    assert apply_support(torch.zeros((0, 3)), 0.45, 20.0).shape == (0, 3)


def test_options_are_checked_by_name() -> None:
    check_support(0.2, None, 20)  # off
    with pytest.raises(ConfigError, match="support_radius='abc'"):
        check_support(0.2, None, "abc")  # checked with support off too
    with pytest.raises(ConfigError, match=r"isolated_threshold=0.2: .* between the threshold \(0.3\) and 1"):
        check_support(0.3, 0.2, 20)
    with pytest.raises(ConfigError, match="isolated_threshold=1.0"):
        check_support(0.3, 1.0, 20)
    with pytest.raises(ConfigError, match="support_radius=0: .* positive number"):
        check_support(0.2, 0.45, 0)
    with pytest.raises(ConfigError, match="support_radius=True"):
        check_support(0.2, 0.45, True)
