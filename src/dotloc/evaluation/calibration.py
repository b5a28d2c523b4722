"""Detection recall and precision at a radius, and whether confidences separate true from false.

A detector's points at its operating threshold are matched one-to-one to the ground truth
within ``radius`` pixels, **highest confidence first** (a prediction takes its closest free GT
point; between equal confidences the closer pair wins), by the project's greedy matching
(:func:`dotloc.matching.radius_pairs`, :func:`dotloc.matching.greedy_match`). A matched
prediction is a true positive (TP), the others false positives (FP); unmatched GT points are
false negatives. Distances ``<= radius`` count.

Over many frames (:func:`score_detections`) the counts are pooled; recall, precision and F1
follow :class:`~dotloc.evaluation.f1.MatchCounts` (0 / 0 is 1 when the other side is empty
too, else 0). The confidences are scored as a classifier of TP against FP:

- ``auroc``: torchmetrics' binary AUROC of confidence for TP (1) against FP (0); 1.0 when
  every TP is more confident than every FP, 0.0 reversed, 0.5 for no separation. ``None``
  when it is undefined: no TP or no FP (no predictions, all TP, all FP).
- ``ece``: torchmetrics' binary calibration error (``n_bins`` equal bins on [0, 1], l1):
  ``sum_b n_b / N * |fraction true_b - mean confidence_b|``. ``None`` with no predictions, or
  when a confidence lies outside [0, 1] (MSE-trained heads read as output / 500): those are
  no probabilities. torchmetrics puts a confidence of exactly 1.0 in a bin of its own.
- ``reliability``: per bin ``[k / n_bins, (k + 1) / n_bins)`` (the last one closed at 1): the
  count, mean confidence and fraction of TP (``None`` for an empty bin), the same binning as
  the ECE (1.0 joins the last bin here).

With a :class:`~dotloc.evaluation.bootstrap.Resampling`, recall and precision get percentile
intervals from resampling **sequences** with replacement (a cluster bootstrap: frames of one
flight move together); a replicate's rates follow the same rules for 0 / 0.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch

from dotloc.errors import ConfigError
from dotloc.evaluation.bootstrap import Interval, Resampling
from dotloc.evaluation.f1 import MatchCounts
from dotloc.evaluation.frames import Frame, Key, check_unique, sort_key
from dotloc.matching import greedy_match, radius_pairs

DEFAULT_RADIUS = 10.0
DEFAULT_BINS = 10


def _check(radius: float, n_bins: int) -> None:
    if not radius >= 0:
        raise ConfigError(f"calibration: the matching radius must be >= 0 px; got {radius!r}.")
    if int(n_bins) < 1:
        raise ConfigError(f"calibration: n_bins must be >= 1; got {n_bins!r}.")


def true_positives(pred: np.ndarray, gt: np.ndarray, radius: float = DEFAULT_RADIUS) -> np.ndarray:
    """Which of the (N, 3) predictions x, y, confidence are matched to one of the (M, 2) GT
    points within ``radius`` px, one-to-one, highest confidence first (see the module docs).

    Returns a boolean array (N,).
    """
    _check(radius, 1)
    pred = np.asarray(pred, dtype=np.float64).reshape(-1, 3)
    gt = np.asarray(gt, dtype=np.float64).reshape(-1, 2)
    if len(pred) == 0 or len(gt) == 0:
        return np.zeros(len(pred), dtype=bool)
    p, g = torch.from_numpy(pred), torch.from_numpy(gt)
    i, j, d = radius_pairs(p, g, float(radius))
    by_distance = torch.sort(d, stable=True).indices  # equal confidences: the closer pair first
    i, j = i[by_distance], j[by_distance]
    match_pred, _ = greedy_match(i, j, p[i, 2], len(pred), len(gt))
    return (match_pred >= 0).numpy()


@dataclass(frozen=True)
class ReliabilityBin:
    """One confidence bin ``[low, high)``: how many points, their mean confidence and the
    fraction of them that are true positives (``None`` when the bin is empty)."""

    low: float
    high: float
    count: int
    mean_confidence: float | None
    fraction_true: float | None

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly fields."""
        return {
            "low": self.low,
            "high": self.high,
            "count": self.count,
            "mean_confidence": self.mean_confidence,
            "fraction_true": self.fraction_true,
        }


def _bin_edges(n_bins: int) -> torch.Tensor:
    return torch.linspace(0, 1, int(n_bins) + 1, dtype=torch.float64)  # torchmetrics' boundaries


def _probabilities(confidence: np.ndarray) -> bool:
    return bool(len(confidence)) and bool(((confidence >= 0) & (confidence <= 1)).all())


def reliability_table(
    confidence: np.ndarray, true: np.ndarray, n_bins: int = DEFAULT_BINS
) -> tuple[ReliabilityBin, ...]:
    """Per bin of [0, 1]: count, mean confidence and fraction true; empty with no predictions
    or confidences outside [0, 1]."""
    _check(0.0, n_bins)
    conf = np.asarray(confidence, dtype=np.float64).reshape(-1)
    true = np.asarray(true, dtype=bool).reshape(-1)
    if not _probabilities(conf):
        return ()
    edges = _bin_edges(n_bins)
    index = torch.bucketize(torch.from_numpy(conf), edges, right=True) - 1
    index = index.clamp(0, int(n_bins) - 1).numpy()
    count = np.bincount(index, minlength=n_bins)
    conf_sum = np.bincount(index, weights=conf, minlength=n_bins)
    true_sum = np.bincount(index, weights=true.astype(np.float64), minlength=n_bins)
    bounds = edges.tolist()
    return tuple(
        ReliabilityBin(
            bounds[k],
            bounds[k + 1],
            int(count[k]),
            float(conf_sum[k] / count[k]) if count[k] else None,
            float(true_sum[k] / count[k]) if count[k] else None,
        )
        for k in range(int(n_bins))
    )


def confidence_auroc(confidence: np.ndarray, true: np.ndarray) -> float | None:
    """AUROC of ``confidence`` for true (TP) against false (FP) points; ``None`` without both."""
    from torchmetrics.functional.classification import binary_auroc

    conf = np.asarray(confidence, dtype=np.float64).reshape(-1)
    true = np.asarray(true, dtype=bool).reshape(-1)
    if not true.any() or true.all():
        return None
    return float(binary_auroc(torch.from_numpy(conf), torch.from_numpy(true.astype(np.int64))))


def calibration_error(
    confidence: np.ndarray, true: np.ndarray, n_bins: int = DEFAULT_BINS
) -> float | None:
    """Expected calibration error (l1, ``n_bins`` bins) of ``confidence`` as the probability of
    being true; ``None`` with no predictions or confidences outside [0, 1]."""
    from torchmetrics.functional.classification import binary_calibration_error

    _check(0.0, n_bins)
    conf = np.asarray(confidence, dtype=np.float64).reshape(-1)
    true = np.asarray(true, dtype=bool).reshape(-1)
    if not _probabilities(conf):
        return None
    return float(
        binary_calibration_error(
            torch.from_numpy(conf),
            torch.from_numpy(true.astype(np.int64)),
            n_bins=int(n_bins),
            norm="l1",
        )
    )


def _rates(tp: np.ndarray, fp: np.ndarray, fn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Recall and precision of count arrays with :class:`MatchCounts`' rules for 0 / 0."""
    found, predicted = tp + fn, tp + fp
    with np.errstate(divide="ignore", invalid="ignore"):
        recall = np.where(found > 0, tp / found, (fp == 0).astype(np.float64))
        precision = np.where(predicted > 0, tp / predicted, (fn == 0).astype(np.float64))
    return recall, precision


@dataclass(frozen=True)
class DetectionCalibration:
    """Pooled detection counts at ``radius`` and how the confidences separate TP from FP.

    ``recall_ci`` / ``precision_ci``: the sequence-bootstrap intervals (with a resampling);
    ``per_sequence``: the same figures of each sequence, in id order (without intervals).
    """

    radius: float
    n_frames: int
    counts: MatchCounts
    auroc: float | None
    ece: float | None
    reliability: tuple[ReliabilityBin, ...]
    recall_ci: Interval | None = None
    precision_ci: Interval | None = None
    per_sequence: dict[Key, DetectionCalibration] = field(default_factory=dict)

    @property
    def recall(self) -> float:
        """TP / GT points (pooled)."""
        return self.counts.recall

    @property
    def precision(self) -> float:
        """TP / predictions (pooled)."""
        return self.counts.precision

    @property
    def f1(self) -> float:
        """2 TP / (2 TP + FP + FN)."""
        return self.counts.f1

    @property
    def points_per_frame(self) -> float:
        """Predictions per frame (0 without frames)."""
        return (self.counts.tp + self.counts.fp) / self.n_frames if self.n_frames else 0.0

    @property
    def people_per_frame(self) -> float:
        """GT points per frame (0 without frames)."""
        return (self.counts.tp + self.counts.fn) / self.n_frames if self.n_frames else 0.0

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly: counts, rates, intervals (``recall_ci95``, ``precision_ci95`` at a
        level of 0.95), AUROC, ECE, reliability, per sequence (without its reliability)."""
        out: dict[str, Any] = {
            "radius": self.radius,
            "n_frames": self.n_frames,
            "tp": self.counts.tp,
            "fp": self.counts.fp,
            "fn": self.counts.fn,
            "recall": self.recall,
            "precision": self.precision,
            "f1": self.f1,
            "points_per_frame": self.points_per_frame,
            "people_per_frame": self.people_per_frame,
            "auroc": self.auroc,
            "ece": self.ece,
            "reliability": [b.as_dict() for b in self.reliability],
        }
        if self.recall_ci is not None and self.precision_ci is not None:
            pct = f"{100 * self.recall_ci.level:g}"
            out[f"recall_ci{pct}"] = self.recall_ci.as_dict()
            out[f"precision_ci{pct}"] = self.precision_ci.as_dict()
        if self.per_sequence:
            out["per_sequence"] = {
                str(k): {key: v for key, v in s.as_dict().items() if key != "reliability"}
                for k, s in self.per_sequence.items()
            }
        return out


def _summarise(
    confidence: np.ndarray, true: np.ndarray, counts: MatchCounts, n_frames: int,
    radius: float, n_bins: int,
) -> DetectionCalibration:  # fmt: skip
    return DetectionCalibration(
        float(radius),
        n_frames,
        counts,
        confidence_auroc(confidence, true),
        calibration_error(confidence, true, n_bins),
        reliability_table(confidence, true, n_bins),
    )


def score_detections(
    frames: Iterable[Frame],
    radius: float = DEFAULT_RADIUS,
    n_bins: int = DEFAULT_BINS,
    resampling: Resampling | None = None,
    by_sequence: bool = True,
) -> DetectionCalibration:
    """Recall, precision, F1, points and people per frame, AUROC, ECE and the reliability table
    of ``frames`` at ``radius`` px (see the module docs for the undefined cases).

    ``resampling`` given: 95 % (its ``level``) intervals of recall and precision over the
    frames' sequences. ``by_sequence``: also each sequence's figures in ``per_sequence``.

    Raises:
        ConfigError: a negative radius or ``n_bins`` below 1.
        DataError: a (sequence, frame) pair appears twice.
    """
    _check(radius, n_bins)
    frames = check_unique(frames)
    groups: dict[tuple[int, int | str], list[tuple[np.ndarray, np.ndarray, MatchCounts]]] = {}
    names: dict[tuple[int, int | str], Key] = {}
    for f in frames:
        true = true_positives(f.pred, f.gt, radius)
        tp = int(true.sum())
        counts = MatchCounts(tp, len(true) - tp, len(f.gt) - tp)
        key = sort_key(f.sequence)
        names[key] = f.sequence
        groups.setdefault(key, []).append((f.pred[:, 2], true, counts))
    per_sequence: dict[Key, DetectionCalibration] = {}
    conf_all, true_all, seq_counts = [], [], []
    for key in sorted(groups):
        rows = groups[key]
        conf = np.concatenate([r[0] for r in rows])
        true = np.concatenate([r[1] for r in rows])
        counts = sum((r[2] for r in rows), MatchCounts())
        conf_all.append(conf)
        true_all.append(true)
        seq_counts.append(counts)
        if by_sequence:
            per_sequence[names[key]] = _summarise(conf, true, counts, len(rows), radius, n_bins)
    conf = np.concatenate(conf_all) if conf_all else np.zeros(0)
    true = np.concatenate(true_all) if true_all else np.zeros(0, dtype=bool)
    pooled = _summarise(conf, true, sum(seq_counts, MatchCounts()), len(frames), radius, n_bins)
    recall_ci = precision_ci = None
    if resampling is not None and seq_counts:
        tp, fp, fn = (
            np.array([getattr(c, k) for c in seq_counts], float) for k in ("tp", "fp", "fn")
        )
        weights = resampling.counts(len(seq_counts))
        recall, precision = _rates(weights @ tp, weights @ fp, weights @ fn)
        n = len(seq_counts)
        recall_ci = resampling.interval(pooled.recall, recall, "sequence", n)
        precision_ci = resampling.interval(pooled.precision, precision, "sequence", n)
    return DetectionCalibration(
        pooled.radius, pooled.n_frames, pooled.counts, pooled.auroc, pooled.ece,
        pooled.reliability, recall_ci, precision_ci, per_sequence,
    )  # fmt: skip
