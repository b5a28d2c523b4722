"""Factor intervals over flights: hand-computed ratios and their bootstrap intervals."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.flight_intervals import factor_interval, rate_factor_interval


def test_factor_of_means_and_of_pooled_rates():
    ref, cand = np.array([0.2, 0.4]), np.array([0.1, 0.1])
    tr = factor_interval(ref, cand, n_boot=500, seed=1)
    assert tr.estimate == pytest.approx(3.0)
    # the draws are {both}, {first twice} and {second twice}: 3.0, 2.0 and 4.0
    assert 2.0 - 1e-9 <= tr.low <= tr.estimate <= tr.high <= 4.0 + 1e-9
    assert tr.low == pytest.approx(2.0) and tr.high == pytest.approx(4.0)
    assert tr.unit == "flight" and tr.n_units == 2
    sw = rate_factor_interval(np.array([10, 30]), np.array([5, 5]), n_boot=200)
    assert sw.estimate == pytest.approx(4.0)
    assert sw.low == pytest.approx(2.0) and sw.high == pytest.approx(6.0)
    same = factor_interval(np.array([0.3, 0.1, 0.2]), np.array([0.3, 0.1, 0.2]), n_boot=100)
    assert (same.estimate, same.low, same.high) == (1.0, 1.0, 1.0)
    assert factor_interval(np.zeros(2), np.zeros(2), n_boot=10).estimate == 1.0
    assert factor_interval(np.array([0.1]), np.zeros(1), n_boot=10).estimate == np.inf
    one = factor_interval(np.array([0.5]), np.array([0.25]), n_boot=50)
    assert (one.low, one.high) == (2.0, 2.0)


def test_factor_interval_refuses_bad_input():
    with pytest.raises(ConfigError, match="differ in shape"):
        factor_interval(np.array([0.1, 0.2]), np.array([0.1]))
    with pytest.raises(ConfigError, match="n_boot"):
        rate_factor_interval(np.array([1.0]), np.array([1.0]), n_boot=0)
    with pytest.raises(ConfigError, match="level"):
        factor_interval(np.array([0.1]), np.array([0.1]), level=1.5)
    with pytest.raises(ConfigError, match="at least one flight"):
        factor_interval(np.array([]), np.array([]))
