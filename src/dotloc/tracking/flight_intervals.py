"""How many times better one tracker is than another, with a bootstrap interval over flights.

A tracker's flight-level numbers come from a handful of flights, and one sparse flight can set
the mean (27 people: one id more moves its relative count error by 0.04). So a claim such as
"Tr-nMAE three times lower" is a ratio of two means over the same flights, and its interval
comes from a **paired** bootstrap that draws flights with replacement and recomputes both means
on the same draw (the flights are the unit, as sequences are in
:mod:`dotloc.evaluation.bootstrap`).

* :func:`factor_interval` (Tr-nMAE): ``mean(reference) / mean(candidate)`` of per-flight values;
* :func:`rate_factor_interval` (ID switches per 100 GT ids): ``sum(ref events) / sum(cand
  events)`` over the drawn flights, the ratio of the two pooled rates (the GT ids cancel).

A factor above 1 means the candidate is better (smaller errors).
"""

from __future__ import annotations

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.bootstrap import Interval


def _draws(n: int, n_boot: int, seed: int) -> np.ndarray:
    if n < 1:
        raise ConfigError("factor interval: needs at least one flight.")
    if int(n_boot) < 1:
        raise ConfigError(f"factor interval: n_boot must be >= 1, got {n_boot!r}.")
    return np.random.default_rng(seed).integers(0, n, size=(int(n_boot), n))


def _interval(estimate: float, replicates: np.ndarray, level: float, n_boot: int, n: int) -> Interval:
    if not 0.0 < level < 1.0:
        raise ConfigError(f"factor interval: level must be in (0, 1), got {level!r}.")
    finite = replicates[np.isfinite(replicates)]
    tail = (1.0 - level) / 2.0
    low, high = (np.quantile(finite, [tail, 1.0 - tail]) if finite.size else (np.nan, np.nan))
    return Interval(float(estimate), float(low), float(high), level, int(n_boot), "flight", n)


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num / den; 1 where both are 0 (no errors either way), inf where only den is."""
    safe = np.where(den > 0, den, 1.0)
    return np.where(den > 0, num / safe, np.where(num > 0, np.inf, 1.0))


def _paired_factor(reference, candidate, pool, n_boot: int, level: float, seed: int) -> Interval:
    """``pool(reference) / pool(candidate)`` and its paired bootstrap over flights."""
    ref = np.asarray(reference, float)
    cand = np.asarray(candidate, float)
    if ref.shape != cand.shape or ref.ndim != 1:
        raise ConfigError(f"factor interval: per-flight values differ in shape: {ref.shape}, {cand.shape}.")
    idx = _draws(len(ref), n_boot, seed)
    estimate = _ratio(np.array(pool(ref, axis=0)), np.array(pool(cand, axis=0)))
    replicates = _ratio(pool(ref[idx], axis=1), pool(cand[idx], axis=1))
    return _interval(float(estimate), replicates, level, n_boot, len(ref))


def factor_interval(
    reference: np.ndarray,
    candidate: np.ndarray,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> Interval:
    """``mean(reference) / mean(candidate)`` of per-flight errors (same flights, same order)."""
    return _paired_factor(reference, candidate, np.mean, n_boot, level, seed)


def rate_factor_interval(
    reference_events: np.ndarray,
    candidate_events: np.ndarray,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
) -> Interval:
    """``sum(reference_events) / sum(candidate_events)`` per flight (e.g. ID switches)."""
    return _paired_factor(reference_events, candidate_events, np.sum, n_boot, level, seed)
