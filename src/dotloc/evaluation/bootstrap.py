"""Bootstrap intervals for L-mAP, and paired differences between models on one test split.

Frames of a drone flight are not independent: neighbouring frames of one sequence show the same
scene, people and altitude, so their errors move together. Resampling frames as if they were
independent makes the interval too narrow. The default unit is therefore the **sequence** (a
cluster bootstrap: draw sequences with replacement, keep all their frames), and **frames** only
when the split has too few sequences for that (fewer than :data:`MIN_SEQUENCES`), which is
said in the result (``unit``).

Each replicate re-weights the evaluation instead of re-matching it: matching is per frame, so a
frame drawn k times contributes its detections k times to the pooled ranking. With one
operating point per run of tied detections this gives the L-AP of the resampled set exactly
(a run of k copies of a true positive adds k recall steps at the same interpolated precision),
and weights of 1 give :func:`~dotloc.evaluation.lap.evaluate_lap`'s value to the last digit.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame, sort_key
from dotloc.evaluation.lap import Mode, RankedMatches, rank_matches

Unit = Literal["auto", "sequence", "frame"]
UNITS = ("auto", "sequence", "frame")
#: With fewer sequences than this, ``unit="auto"`` resamples frames.
MIN_SEQUENCES = 10
#: Replicates scored at a time (bounds memory: chunk x operating points float64 arrays).
CHUNK = 128


@dataclass(frozen=True)
class Interval:
    """A point estimate with its percentile bootstrap interval (same units as the estimate)."""

    estimate: float
    low: float
    high: float
    level: float
    n_boot: int
    unit: str
    n_units: int

    def as_dict(self) -> dict[str, object]:
        """JSON-friendly: ``{"estimate", "ci": [low, high], "level", "n_boot", "unit", "n_units"}``."""
        return {
            "estimate": self.estimate,
            "ci": [self.low, self.high],
            "level": self.level,
            "n_boot": self.n_boot,
            "unit": self.unit,
            "n_units": self.n_units,
        }


@dataclass(frozen=True)
class Resampling:
    """How a percentile bootstrap resamples: ``n_boot`` replicates, each drawing as many units
    as there are with replacement from ``numpy.random.default_rng(seed)``, and the two-sided
    interval at ``level``. The one bootstrap of dotloc: L-mAP over sequences or frames here,
    tracker factors over flights (:mod:`dotloc.tracking.flight_intervals`).

    Raises:
        ConfigError: ``n_boot`` below 1 or ``level`` outside (0, 1).
    """

    n_boot: int = 1000
    level: float = 0.95
    seed: int = 0

    def __post_init__(self) -> None:
        if int(self.n_boot) < 1:
            raise ConfigError(f"bootstrap n_boot must be >= 1, got {self.n_boot!r}")
        if not 0.0 < float(self.level) < 1.0:
            raise ConfigError(
                f"bootstrap level must be in (0, 1), e.g. 0.95; got {self.level!r}"
            )

    def draws(self, n_units: int) -> np.ndarray:
        """(n_boot, n_units) indices of the units each replicate draws."""
        rng = np.random.default_rng(self.seed)
        return rng.integers(0, n_units, size=(int(self.n_boot), n_units))

    def counts(self, n_units: int) -> np.ndarray:
        """(n_boot, n_units) counts: how often each unit is drawn in each replicate."""
        picks = self.draws(n_units)
        return np.stack([np.bincount(row, minlength=n_units) for row in picks]).astype(np.float64)

    def interval(
        self, estimate: float, replicates: np.ndarray, unit: str, n_units: int
    ) -> Interval:
        """The percentile interval of the finite ``replicates`` around ``estimate`` (NaN bounds
        when none is finite)."""
        values = np.asarray(replicates, dtype=np.float64)
        finite = values[np.isfinite(values)]
        tail = (1.0 - float(self.level)) / 2.0
        low, high = np.quantile(finite, [tail, 1.0 - tail]) if finite.size else (np.nan, np.nan)
        return Interval(
            float(estimate), float(low), float(high), float(self.level), int(self.n_boot), unit,
            n_units,
        )


def _check_unit(unit: str) -> None:
    if unit not in UNITS:
        raise ConfigError(f"bootstrap unit must be one of {UNITS}, got {unit!r}")


def _unit_keys(frames: Sequence[Frame], unit: str) -> list[object]:
    """The resampling unit of each frame: its sequence, or the frame itself."""
    if unit == "sequence":
        return [sort_key(f.sequence) for f in frames]
    return [(sort_key(f.sequence), sort_key(f.frame)) for f in frames]


def choose_unit(frames: Sequence[Frame], unit: Unit = "auto") -> str:
    """``sequence`` or ``frame``: ``auto`` takes sequences when there are at least
    :data:`MIN_SEQUENCES` of them, else frames."""
    if unit != "auto":
        return unit
    n_seq = len({sort_key(f.sequence) for f in frames})
    return "sequence" if n_seq >= MIN_SEQUENCES else "frame"


def weighted_lmap(ranked: RankedMatches, frame_weights: np.ndarray) -> np.ndarray:
    """L-mAP (percent) of each row of ``frame_weights`` (R, G): weights of the evaluated frames.

    AP at each threshold is ``sum_i (w_i tp_i / n_gt) * max_{j >= i} precision_j`` over the
    operating points of the pooled ranking, the VOC all-point area of the weighted curve.
    """
    w = np.asarray(frame_weights, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != len(ranked.n_gt_per_frame):
        raise DataError(f"frame_weights must be (R, {len(ranked.n_gt_per_frame)}); got {w.shape}.")
    n_gt = w @ ranked.n_gt_per_frame  # (R,)
    det_w = w[:, ranked.frame]  # (R, N)
    total = np.cumsum(det_w, axis=1)
    ends = ranked.block_ends
    aps = np.zeros((w.shape[0], len(ranked.keys)))
    if det_w.shape[1] == 0:
        return aps.mean(axis=1)
    for t in range(len(ranked.keys)):
        tp = np.cumsum(det_w * ranked.tp[t], axis=1)
        tp_at, total_at = (tp, total) if ends is None else (tp[:, ends], total[:, ends])
        precision = tp_at / np.maximum(1.0, total_at)
        interpolated = np.maximum.accumulate(precision[:, ::-1], axis=1)[:, ::-1]
        gained = np.diff(tp_at, axis=1, prepend=0.0)
        aps[:, t] = (gained * interpolated).sum(axis=1) / np.maximum(1.0, n_gt) * 100.0
    return aps.mean(axis=1)


def _unit_index(ranked: RankedMatches, unit: str, keys: list[object] | None = None) -> tuple[list[object], np.ndarray]:
    """The resampling units of all given frames (sorted) and the unit of each evaluated frame."""
    if keys is None:
        keys = sorted(set(_unit_keys(list(ranked.frames), unit)), key=str)
    index = {k: i for i, k in enumerate(keys)}
    return keys, np.array([index[k] for k in _unit_keys(list(ranked.evaluated), unit)], dtype=np.int64)


def _replicates(ranked: RankedMatches, unit_of_frame: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """L-mAP of each row of ``counts`` (R, U): how often each unit is drawn.

    The cumulative TP and detection counts of a replicate are ``counts @ per-unit cumulative
    counts``: one matrix product per threshold (BLAS) instead of a cumulative sum per replicate.
    """
    n_units = counts.shape[1]
    det_unit = unit_of_frame[ranked.frame]  # (N,) unit of each ranked detection
    n_det = len(det_unit)
    n_gt = counts @ np.bincount(unit_of_frame, weights=ranked.n_gt_per_frame, minlength=n_units)
    out = np.zeros(len(counts))
    if n_det == 0:
        return out
    ends = ranked.block_ends if ranked.block_ends is not None else np.arange(n_det)
    one_hot = np.zeros((n_det, n_units))
    one_hot[np.arange(n_det), det_unit] = 1.0
    total_u = np.cumsum(one_hot, axis=0)[ends]  # (E, U) detections of each unit up to each point
    for t in range(len(ranked.keys)):
        tp_u = np.cumsum(one_hot * ranked.tp[t][:, None], axis=0)[ends]  # (E, U)
        for start in range(0, len(counts), CHUNK):
            c = counts[start : start + CHUNK]
            tp, total = c @ tp_u.T, c @ total_u.T  # (R, E)
            precision = tp / np.maximum(1.0, total)
            interpolated = np.maximum.accumulate(precision[:, ::-1], axis=1)[:, ::-1]
            gained = np.diff(tp, axis=1, prepend=0.0)
            ap = (gained * interpolated).sum(axis=1) / np.maximum(1.0, n_gt[start : start + CHUNK]) * 100.0
            out[start : start + CHUNK] += ap
    return out / len(ranked.keys)


def lmap_interval(
    frames: Iterable[Frame],
    thresholds: Sequence[float] | None = None,
    mode: Mode = "toolkit",
    relative: bool = False,
    unit: Unit = "auto",
    **resampling: Any,
) -> Interval:
    """L-mAP with a percentile bootstrap interval, resampling sequences (or frames).

    ``resampling``: the fields of :class:`Resampling` (``n_boot``, ``level``, ``seed``). Units
    are drawn among all given frames' sequences (frames), so a sequence the toolkit skips still
    counts as a draw that adds nothing, as it does in the evaluation itself.
    """
    boot = Resampling(**resampling)
    _check_unit(unit)
    frames = list(frames)
    ranked = rank_matches(frames, thresholds, mode, relative)
    chosen = choose_unit(list(ranked.frames), unit)
    all_keys, unit_of_frame = _unit_index(ranked, chosen)
    estimate = float(weighted_lmap(ranked, np.ones((1, len(ranked.evaluated))))[0])
    values = _replicates(ranked, unit_of_frame, boot.counts(len(all_keys)))
    return boot.interval(estimate, values, chosen, len(all_keys))


def paired_difference(
    runs_a: Sequence[Iterable[Frame]],
    runs_b: Sequence[Iterable[Frame]],
    thresholds: Sequence[float] | None = None,
    mode: Mode = "toolkit",
    relative: bool = False,
    unit: Unit = "auto",
    **resampling: Any,
) -> Interval:
    """Mean L-mAP of ``runs_a`` minus mean L-mAP of ``runs_b``, with a paired bootstrap interval.

    Every run is one model's predictions on the same test split (e.g. one run per seed). Each
    replicate draws one resample of the split's units and scores every run on it, so the
    difference keeps the pairing by image; seeds are pooled by averaging within each side.
    The difference is significant at ``level`` when the interval excludes 0. ``resampling``:
    the fields of :class:`Resampling` (``n_boot``, ``level``, ``seed``).
    """
    boot = Resampling(**resampling)
    _check_unit(unit)
    runs_a, runs_b = [list(r) for r in runs_a], [list(r) for r in runs_b]
    if not runs_a or not runs_b:
        raise DataError("paired_difference needs at least one run on each side.")
    ranked = [rank_matches(r, thresholds, mode, relative) for r in (*runs_a, *runs_b)]
    keys_of = [set(_unit_keys(list(r.frames), "frame")) for r in ranked]
    if any(k != keys_of[0] for k in keys_of):
        raise DataError(
            "paired_difference: the runs were not evaluated on the same frames; pair runs of "
            "one test split (same dataset, split and styles)."
        )
    chosen = choose_unit(list(ranked[0].frames), unit)
    all_keys, _ = _unit_index(ranked[0], chosen)
    counts = boot.counts(len(all_keys))
    ones = np.ones((1, len(all_keys)))
    side = np.zeros((2, len(counts)))
    point = np.zeros(2)
    for i, r in enumerate(ranked):
        _, unit_of_frame = _unit_index(r, chosen, all_keys)
        s, n = (0, len(runs_a)) if i < len(runs_a) else (1, len(runs_b))
        side[s] += _replicates(r, unit_of_frame, counts) / n
        point[s] += _replicates(r, unit_of_frame, ones)[0] / n
    return boot.interval(point[0] - point[1], side[0] - side[1], chosen, len(all_keys))
