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
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.calibration import DEFAULT_RADIUS, true_positives
from dotloc.evaluation.f1 import MatchCounts
from dotloc.evaluation.frames import Frame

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

    def value(i: int) -> tuple[float, float]:
        rows = [sweep[i] for sweep in sweeps.values()]
        mean_f1 = float(np.mean([r.f1 for r in rows]))
        if rule == "f1":
            return (mean_f1, 0.0)
        return (min(min(r.recall, r.precision) for r in rows), mean_f1)

    values = [value(i) for i in range(len(levels))]
    best = max(values)
    return levels[values.index(best)]  # the first (lowest) of equal values
