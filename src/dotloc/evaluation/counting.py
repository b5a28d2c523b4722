"""Counting errors: MAE, RMSE and nMAE (per image, /(gt+1)) of per-image counts.

nMAE, the normalised MAE of images, divides each image's absolute error by its true count plus
one, ``mean(|pred - gt| / (gt + 1))``, so empty images do not divide by zero. It is not the
tracking evaluation's Tr-nMAE (per flight, /gt: ``|#track ids - #GT ids| / #GT ids``, flights
without people left out; :mod:`dotloc.tracking.counts`), and the two keys differ: ``nmae`` here,
``tr_nmae`` there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from statistics import fmean

import numpy as np

from dotloc.errors import DataError
from dotloc.evaluation.frames import Frame, Key, sort_key


@dataclass(frozen=True)
class CountErrors:
    """Counting errors over ``n_images`` images (NaN when there are none); ``nmae`` is nMAE
    (per image, /(gt+1))."""

    mae: float
    rmse: float
    nmae: float
    n_images: int

    def as_dict(self) -> dict[str, float]:
        """The errors as a flat dict."""
        return {
            "mae": self.mae,
            "rmse": self.rmse,
            "nmae": self.nmae,
            "n_images": float(self.n_images),
        }


def count_errors(pred_counts: Sequence[float], gt_counts: Sequence[float]) -> CountErrors:
    """MAE, RMSE and nMAE (per image, /(gt+1)) of predicted against true per-image counts."""
    pred = np.asarray(pred_counts, dtype=np.float64).reshape(-1)
    gt = np.asarray(gt_counts, dtype=np.float64).reshape(-1)
    if pred.shape != gt.shape:
        raise DataError(
            f"Got {pred.size} predicted counts for {gt.size} images; they must pair up."
        )
    if not (np.isfinite(pred).all() and np.isfinite(gt).all()):
        raise DataError("Counts must be finite numbers.")
    if pred.size == 0:
        return CountErrors(float("nan"), float("nan"), float("nan"), 0)
    err = np.abs(pred - gt)
    # exactly rounded sums: the same value whatever the frame order or the CPU's SIMD width
    return CountErrors(
        mae=fmean(err.tolist()),
        rmse=math.sqrt(fmean((err**2).tolist())),
        nmae=fmean((err / (gt + 1.0)).tolist()),
        n_images=int(pred.size),
    )


def _count(frame: Frame, min_confidence: float | None) -> int:
    if min_confidence is None:
        return len(frame.pred)
    return int(np.count_nonzero(frame.pred[:, 2] >= min_confidence))


def frame_count_errors(frames: Iterable[Frame], min_confidence: float | None = None) -> CountErrors:
    """Counting errors over frames; a frame's count is its number of predictions (with
    confidence >= ``min_confidence`` when given)."""
    frames = list(frames)
    return count_errors([_count(f, min_confidence) for f in frames], [len(f.gt) for f in frames])


def count_errors_by_sequence(
    frames: Iterable[Frame], min_confidence: float | None = None
) -> dict[Key, CountErrors]:
    """Counting errors of each sequence's images, sequences in id order."""
    groups: dict[tuple[int, int | str], list[Frame]] = {}
    for f in frames:
        groups.setdefault(sort_key(f.sequence), []).append(f)
    return {
        fs[0].sequence: frame_count_errors(fs, min_confidence) for _, fs in sorted(groups.items())
    }
