"""A detector's operating threshold, chosen on validation frames.

A point detector keeps the peaks whose confidence reaches its threshold (``extraction.threshold``,
0.2 by default). On sparse, cluttered frames a low threshold gives many false points; a high one
loses people. :func:`threshold_sweep` scores every candidate threshold from one set of points
extracted at the lowest of them: peaks do not depend on the threshold, and the matching takes the
most confident point first (:func:`~dotloc.evaluation.calibration.true_positives`), so the points
of a higher threshold, and their matches, are a prefix of the lowest one's. The counts at each
threshold are exactly what extracting at that threshold gives.

:func:`choose_threshold` picks one threshold for several validation sets (say flights of two
frame sizes):

- ``balanced`` (default): the threshold whose worst set has the highest ``min(recall,
  precision)``: the operating point that holds on every set, as "recall and precision >= x on
  every set" asks; equal values go to the higher mean F1;
- ``f1``: the highest mean F1 over the sets.

Ties go to the lower threshold (more recall). Choose on validation frames only: a threshold chosen
on the frames it is then scored on is not a result.

With neighbour support (:mod:`dotloc.neighbour_support`) an operating point is a pair: the
threshold and the isolated threshold (with its radius). :func:`support_sweep` scores the
thresholds below an isolated threshold from the points support keeps (the seeds do not depend
on the lower threshold, so the prefix property holds within them), and
:func:`choose_operating_point` picks the best pair by the same rule.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.calibration import DEFAULT_RADIUS, true_positives
from dotloc.evaluation.f1 import MatchCounts
from dotloc.evaluation.frames import Frame
from dotloc.neighbour_support import check_support, supported

RULES = ("balanced", "f1")


@dataclass(frozen=True)
class ThresholdScore:
    """Pooled detection counts and rates of a set of frames at one threshold."""

    threshold: float
    tp: int
    fp: int
    fn: int
    recall: float
    precision: float
    f1: float
    points_per_frame: float

    def as_dict(self) -> dict:
        return asdict(self)


def check_thresholds(thresholds: Iterable[float]) -> list[float]:
    """The thresholds sorted, each checked to be a number in [0, 1)."""
    out = []
    for t in thresholds:
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not 0.0 <= float(t) < 1.0:
            raise ConfigError(f"threshold {t!r}: give numbers in [0, 1), e.g. 0.2 0.3 0.4.")
        out.append(float(t))
    if not out:
        raise ConfigError("no thresholds given: pass at least one, e.g. 0.2 0.3 0.4.")
    return sorted(set(out))


def threshold_sweep(
    frames: Sequence[Frame], thresholds: Iterable[float], radius: float = DEFAULT_RADIUS
) -> list[ThresholdScore]:
    """Pooled recall, precision and F1 of ``frames`` at each threshold (ascending).

    The frames' predictions must hold every point at the lowest threshold (points below it are
    ignored); a threshold below a point set's own extraction threshold cannot add points.
    """
    levels = check_thresholds(thresholds)
    if not frames:
        raise ConfigError("threshold_sweep: no frames to score.")
    confidence, true, n_gt = [], [], 0
    for f in frames:
        keep = f.pred[f.pred[:, 2] >= levels[0]]
        confidence.append(keep[:, 2])
        true.append(true_positives(keep, f.gt, radius))
        n_gt += len(f.gt)
    conf, hit = np.concatenate(confidence), np.concatenate(true)
    scores = []
    for t in levels:
        kept = conf >= t
        tp = int(hit[kept].sum())
        counts = MatchCounts(tp, int(kept.sum()) - tp, n_gt - tp)
        scores.append(
            ThresholdScore(
                t, counts.tp, counts.fp, counts.fn, float(counts.recall),
                float(counts.precision), float(counts.f1), float(kept.sum()) / len(frames),
            )
        )
    return scores


def support_sweep(
    frames: Sequence[Frame],
    thresholds: Iterable[float],
    isolated_threshold: float,
    support_radius: float,
    radius: float = DEFAULT_RADIUS,
) -> list[ThresholdScore]:
    """:func:`threshold_sweep` of the points neighbour support keeps at ``isolated_threshold``
    and ``support_radius`` (pixels), at the ``thresholds`` below ``isolated_threshold``."""
    levels = [t for t in check_thresholds(thresholds) if t < isolated_threshold]
    if not levels:
        raise ConfigError(
            f"isolated threshold {isolated_threshold}: give thresholds below it, e.g. 0.2 0.3."
        )
    check_support(levels[0], isolated_threshold, support_radius)
    kept = [
        dataclasses.replace(f, pred=f.pred[supported(f.pred, isolated_threshold, support_radius)])
        for f in frames
    ]
    return threshold_sweep(kept, levels, radius)


def choose_operating_point(
    candidates: Mapping[Hashable, Mapping[str, Sequence[ThresholdScore]]], rule: str = "balanced"
) -> tuple[Hashable, float]:
    """The best (candidate, threshold) of several sweeps of the same sets by ``rule``:
    ``candidates`` maps a key (say None for no support, or an (isolated threshold, radius)
    pair) to its sweeps (set name -> sweep). Equal values go to the first candidate given."""
    best = None
    for key, sweeps in candidates.items():
        threshold = choose_threshold(sweeps, rule)
        value = operating_value(sweeps, threshold, rule)
        if best is None or value > best[0]:
            best = (value, key, threshold)
    if best is None:
        raise ConfigError("choose_operating_point: no candidates to choose from.")
    return best[1], best[2]


def operating_value(
    sweeps: Mapping[str, Sequence[ThresholdScore]], threshold: float, rule: str = "balanced"
) -> tuple[float, float]:
    """What ``rule`` maximises at ``threshold`` over every set of ``sweeps``: (worst set's
    min(recall, precision), mean F1) for ``balanced``, (mean F1, 0) for ``f1``."""
    rows = [next(s for s in sweep if s.threshold == threshold) for sweep in sweeps.values()]
    mean_f1 = float(np.mean([r.f1 for r in rows]))
    if rule == "f1":
        return (mean_f1, 0.0)
    return (min(min(r.recall, r.precision) for r in rows), mean_f1)


def choose_threshold(
    sweeps: Mapping[str, Sequence[ThresholdScore]], rule: str = "balanced"
) -> float:
    """The threshold that suits every set of ``sweeps`` (set name -> its sweep), by ``rule``."""
    if rule not in RULES:
        raise ConfigError(f"rule {rule!r}: choose one of {list(RULES)}.")
    if not sweeps:
        raise ConfigError("choose_threshold: no sets to choose on.")
    grids = {name: [s.threshold for s in sweep] for name, sweep in sweeps.items()}
    levels = next(iter(grids.values()))
    if any(g != levels for g in grids.values()):
        raise ConfigError("choose_threshold: every set must be swept over the same thresholds.")

    values = [operating_value(sweeps, t, rule) for t in levels]
    best = max(values)
    return levels[values.index(best)]  # the first (lowest) of equal values
