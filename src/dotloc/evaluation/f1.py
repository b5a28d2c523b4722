"""Precision, recall and F1 of points at a radius (greedy one-to-one, closest pairs first).

A prediction is a true positive when it is matched to a GT point within ``radius`` pixels;
pairs are accepted in increasing distance while both ends are free
(:func:`dotloc.matching.match_within_radius`). Empty predictions on an empty image are perfect
(precision = recall = F1 = 1); otherwise 0 / 0 counts as 0.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import torch

from dotloc.errors import ConfigError
from dotloc.evaluation.frames import Frame, Key, sort_key
from dotloc.matching import match_within_radius


@dataclass(frozen=True)
class MatchCounts:
    """True positives, false positives and false negatives; add them to pool images."""

    tp: int = 0
    fp: int = 0
    fn: int = 0

    def __add__(self, other: MatchCounts) -> MatchCounts:
        return MatchCounts(self.tp + other.tp, self.fp + other.fp, self.fn + other.fn)

    @property
    def precision(self) -> float:
        """TP / (TP + FP); 1 when nothing was predicted and nothing was there."""
        n = self.tp + self.fp
        return self.tp / n if n else float(self.fn == 0)

    @property
    def recall(self) -> float:
        """TP / (TP + FN); 1 when there was nothing to find and nothing was predicted."""
        n = self.tp + self.fn
        return self.tp / n if n else float(self.fp == 0)

    @property
    def f1(self) -> float:
        """2 TP / (2 TP + FP + FN); 1 for an empty prediction of an empty image."""
        n = 2 * self.tp + self.fp + self.fn
        return 2 * self.tp / n if n else 1.0

    def as_dict(self) -> dict[str, float]:
        """Counts and rates as a flat dict."""
        return {
            "tp": float(self.tp),
            "fp": float(self.fp),
            "fn": float(self.fn),
            "precision": self.precision,
            "recall": self.recall,
            "f1": self.f1,
        }


def match_counts(pred: np.ndarray, gt: np.ndarray, radius: float = 5.0) -> MatchCounts:
    """TP / FP / FN of (M, >=2) predictions against (N, 2) GT points at ``radius`` pixels."""
    if not radius >= 0:
        raise ConfigError(f"The matching radius must be >= 0; got {radius}.")
    pred = np.atleast_2d(np.asarray(pred, dtype=np.float64)) if np.size(pred) else np.zeros((0, 2))
    gt = np.asarray(gt, dtype=np.float64).reshape(-1, 2)
    if len(pred) == 0 or len(gt) == 0:
        return MatchCounts(0, len(pred), len(gt))
    match_pred, _ = match_within_radius(
        torch.from_numpy(pred[:, :2]), torch.from_numpy(gt[:, :2]), float(radius)
    )
    tp = int((match_pred >= 0).sum())
    return MatchCounts(tp, len(pred) - tp, len(gt) - tp)


def frame_match_counts(
    frames: Iterable[Frame], radius: float = 5.0, min_confidence: float | None = None
) -> MatchCounts:
    """Pooled TP / FP / FN over frames (predictions with confidence >= ``min_confidence``)."""
    total = MatchCounts()
    for f in frames:
        pred = f.pred if min_confidence is None else f.pred[f.pred[:, 2] >= min_confidence]
        total = total + match_counts(pred, f.gt, radius)
    return total


def match_counts_by_sequence(
    frames: Iterable[Frame], radius: float = 5.0, min_confidence: float | None = None
) -> dict[Key, MatchCounts]:
    """Pooled TP / FP / FN of each sequence, sequences in id order."""
    groups: dict[tuple[int, int | str], list[Frame]] = {}
    for f in frames:
        groups.setdefault(sort_key(f.sequence), []).append(f)
    return {
        fs[0].sequence: frame_match_counts(fs, radius, min_confidence)
        for _, fs in sorted(groups.items())
    }
