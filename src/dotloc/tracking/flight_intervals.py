"""How many times better one tracker is than another, with a bootstrap interval over flights.

A tracker's flight-level numbers come from a handful of flights, and one sparse flight can set
the mean (27 people: one id more moves its relative count error by 0.04). So a claim such as
"Tr-nMAE three times lower" is a ratio of two means over the same flights, and its interval
comes from a **paired** bootstrap that draws flights with replacement and recomputes both means
on the same draw (the flights are the unit, as sequences are in
:mod:`dotloc.evaluation.bootstrap`, whose :class:`~dotloc.evaluation.bootstrap.Resampling`
draws the replicates and takes the percentiles of both).

* :func:`factor_interval` (Tr-nMAE): ``mean(reference) / mean(candidate)`` of per-flight values;
* :func:`rate_factor_interval` (ID switches per 100 GT ids): ``sum(ref events) / sum(cand
  events)`` over the drawn flights, the ratio of the two pooled rates (the GT ids cancel).

A factor above 1 means the candidate is better (smaller errors).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.bootstrap import Interval, Resampling


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num / den; 1 where both are 0 (no errors either way), inf where only den is."""
    safe = np.where(den > 0, den, 1.0)
    return np.where(den > 0, num / safe, np.where(num > 0, np.inf, 1.0))


#: Flights are few: their bootstrap takes 2000 replicates unless told otherwise.
N_BOOT = 2000


def _paired_factor(reference, candidate, pool, resampling: dict[str, Any]) -> Interval:
    """``pool(reference) / pool(candidate)`` and its paired bootstrap over flights."""
    boot = Resampling(**{"n_boot": N_BOOT, **resampling})
    ref = np.asarray(reference, float)
    cand = np.asarray(candidate, float)
    if ref.shape != cand.shape or ref.ndim != 1:
        raise ConfigError(f"factor interval: per-flight values differ in shape: {ref.shape}, {cand.shape}.")
    if len(ref) < 1:
        raise ConfigError("factor interval: needs at least one flight.")
    idx = boot.draws(len(ref))
    estimate = _ratio(np.array(pool(ref, axis=0)), np.array(pool(cand, axis=0)))
    replicates = _ratio(pool(ref[idx], axis=1), pool(cand[idx], axis=1))
    return boot.interval(float(estimate), replicates, "flight", len(ref))


def factor_interval(reference: np.ndarray, candidate: np.ndarray, **resampling: Any) -> Interval:
    """``mean(reference) / mean(candidate)`` of per-flight errors (same flights, same order).

    ``resampling``: the fields of :class:`~dotloc.evaluation.bootstrap.Resampling` (``n_boot``,
    default :data:`N_BOOT`; ``level``, default 0.95; ``seed``, default 0).
    """
    return _paired_factor(reference, candidate, np.mean, resampling)


def rate_factor_interval(
    reference_events: np.ndarray, candidate_events: np.ndarray, **resampling: Any
) -> Interval:
    """``sum(reference_events) / sum(candidate_events)`` per flight (e.g. ID switches);
    ``resampling`` as :func:`factor_interval` takes it."""
    return _paired_factor(reference_events, candidate_events, np.sum, resampling)
