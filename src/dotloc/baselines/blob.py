"""A training-free baseline: difference-of-Gaussians blob detection of heads.

A head seen from above is a small roughly round blob, usually darker than its surroundings
(hair). The detector blurs one channel (green, or grey) at ``sigma`` and ``ratio * sigma``
(cv2.GaussianBlur), takes the difference (in grey levels / 255, sign chosen by ``polarity``),
and keeps local maxima of a ``(2 * ceil(sigma) + 1)``-wide max filter (cv2.dilate) that reach
``threshold``. The response at a peak is its confidence. A 4K frame takes about a tenth of a
second on one core.

:func:`tune_blob_detector` picks the parameters on a validation split. L-AP ranks detections by
confidence, so lowering the threshold only appends low-confidence detections and cannot lower
L-mAP (beyond the toolkit's sequence skip): L-mAP chooses the scale and polarity, and the
threshold is then chosen by F1 at ``f1_radius`` (``select_by="lmap"``); ``select_by="f1"``
chooses everything by F1.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any, Literal

import cv2
import numpy as np

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.counting import frame_count_errors
from dotloc.evaluation.f1 import frame_match_counts
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import evaluate_lap

Polarity = Literal["dark", "bright"]
Channel = Literal["green", "grey"]
POLARITIES = ("dark", "bright")
CHANNELS = ("green", "grey")


class BlobDetector:
    """Difference-of-Gaussians head detector; ``detector(image)`` -> (N, 3) x, y, score.

    ``image`` is uint8 H x W x 3 RGB (or H x W grey); points are in image pixels (x = column),
    at most ``max_points`` of the highest scores.
    """

    def __init__(
        self,
        sigma: float = 2.0,
        threshold: float = 0.02,
        polarity: Polarity = "dark",
        channel: Channel = "green",
        ratio: float = 1.6,
        max_points: int | None = 5000,
    ) -> None:
        if not (np.isfinite(sigma) and sigma > 0):
            raise ConfigError(f"BlobDetector sigma must be > 0; got {sigma}.")
        if not (np.isfinite(threshold) and threshold > 0):
            raise ConfigError(
                f"BlobDetector threshold must be > 0 (flat areas have response 0); got {threshold}."
            )
        if polarity not in POLARITIES:
            raise ConfigError(
                f"BlobDetector polarity must be one of {POLARITIES}; got {polarity!r}."
            )
        if channel not in CHANNELS:
            raise ConfigError(f"BlobDetector channel must be one of {CHANNELS}; got {channel!r}.")
        if not ratio > 1:
            raise ConfigError(f"BlobDetector ratio must be > 1; got {ratio}.")
        if max_points is not None and max_points < 1:
            raise ConfigError(f"BlobDetector max_points must be >= 1 or None; got {max_points}.")
        self.sigma = float(sigma)
        self.threshold = float(threshold)
        self.polarity = polarity
        self.channel = channel
        self.ratio = float(ratio)
        self.max_points = max_points

    @property
    def params(self) -> dict[str, Any]:
        """The constructor arguments, e.g. for a config or a results table."""
        return {
            "sigma": self.sigma,
            "threshold": self.threshold,
            "polarity": self.polarity,
            "channel": self.channel,
            "ratio": self.ratio,
            "max_points": self.max_points,
        }

    def __repr__(self) -> str:
        return "BlobDetector(" + ", ".join(f"{k}={v!r}" for k, v in self.params.items()) + ")"

    def _plane(self, image: np.ndarray) -> np.ndarray:
        arr = np.asarray(image)
        if arr.dtype != np.uint8 or not (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] == 3)):
            raise DataError(
                f"BlobDetector expects a uint8 H x W x 3 RGB (or H x W) image; got {arr.dtype} {arr.shape}."
            )
        if arr.ndim == 2:
            plane = arr
        elif self.channel == "green":
            plane = arr[:, :, 1]
        else:
            plane = cv2.cvtColor(np.ascontiguousarray(arr), cv2.COLOR_RGB2GRAY)
        return np.ascontiguousarray(plane, dtype=np.float32) * np.float32(1 / 255)

    def response(self, image: np.ndarray) -> np.ndarray:
        """The DoG response (float32 H x W), positive on blobs of the chosen polarity."""
        plane = self._plane(image)
        fine = cv2.GaussianBlur(plane, (0, 0), self.sigma, borderType=cv2.BORDER_REFLECT)
        coarse = cv2.GaussianBlur(
            plane, (0, 0), self.sigma * self.ratio, borderType=cv2.BORDER_REFLECT
        )
        return coarse - fine if self.polarity == "dark" else fine - coarse

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Detected heads as (N, 3) float64 x, y, score, highest score first."""
        resp = self.response(image)
        size = 2 * math.ceil(self.sigma) + 1
        peak = cv2.dilate(resp, np.ones((size, size), np.uint8), borderType=cv2.BORDER_REPLICATE)
        rows, cols = np.nonzero((resp >= peak) & (resp >= self.threshold))
        scores = resp[rows, cols].astype(np.float64)
        order = np.argsort(-scores, kind="stable")
        if self.max_points is not None:
            order = order[: self.max_points]
        return np.column_stack([cols[order], rows[order], scores[order]]).astype(np.float64)


def tune_blob_detector(
    samples: Iterable[tuple[np.ndarray, np.ndarray, Any, Any]],
    sigmas: Sequence[float] = (1.0, 1.5, 2.0, 3.0, 4.0),
    thresholds: Sequence[float] = (0.005, 0.01, 0.02, 0.04, 0.08),
    polarities: Sequence[Polarity] = ("dark",),
    channel: Channel = "green",
    mode: str = "toolkit",
    f1_radius: float = 5.0,
    select_by: Literal["lmap", "f1"] = "lmap",
    max_points: int | None = 5000,
) -> tuple[BlobDetector, list[dict[str, Any]]]:
    """Grid-search the blob detector on ``samples`` of (image, gt (N, 2), sequence, frame).

    Each image is read once; detections of every (sigma, polarity) at the lowest threshold are
    kept and cut at each threshold. Returns the chosen detector and one table row per
    (sigma, polarity, threshold): L-mAP, L-AP@10, F1 / precision / recall at ``f1_radius``,
    MAE and the number of detections. See the module docstring for ``select_by``.
    """
    if select_by not in ("lmap", "f1"):
        raise ConfigError(f"select_by must be 'lmap' or 'f1'; got {select_by!r}.")
    if not sigmas or not thresholds or not polarities:
        raise ConfigError("tune_blob_detector needs at least one sigma, threshold and polarity.")
    low = min(thresholds)
    combos = [(float(s), p) for s in sigmas for p in polarities]
    detectors = {c: BlobDetector(c[0], low, c[1], channel, max_points=max_points) for c in combos}
    keys: list[tuple[Any, Any, np.ndarray]] = []
    found: dict[tuple[float, str], list[np.ndarray]] = {c: [] for c in combos}
    for n, sample in enumerate(samples):
        try:
            image, gt, sequence, frame = sample
        except (TypeError, ValueError):
            raise DataError(f"Sample {n}: expected (image, gt points, sequence, frame).") from None
        keys.append((sequence, frame, gt))
        for c in combos:
            found[c].append(detectors[c](image))
    if not keys:
        raise DataError("tune_blob_detector got no samples.")
    table: list[dict[str, Any]] = []
    for c in combos:
        for thr in sorted({float(t) for t in thresholds}):
            frames = [
                Frame(seq, frm, gt, det[det[:, 2] >= thr])
                for (seq, frm, gt), det in zip(keys, found[c])
            ]
            lap = evaluate_lap(frames, mode=mode)
            f1 = frame_match_counts(frames, f1_radius)
            table.append(
                {
                    "sigma": c[0],
                    "polarity": c[1],
                    "threshold": thr,
                    "lmap": lap.lmap,
                    "ap@10": lap.ap_at(10),
                    f"f1@{f1_radius:g}": f1.f1,
                    f"precision@{f1_radius:g}": f1.precision,
                    f"recall@{f1_radius:g}": f1.recall,
                    "mae": frame_count_errors(frames).mae,
                    "n_pred": lap.n_pred_total,
                }
            )
    f1_key = f"f1@{f1_radius:g}"
    if select_by == "lmap":
        best_lmap = {}
        for row in table:
            c = (row["sigma"], row["polarity"])
            best_lmap[c] = max(best_lmap.get(c, -1.0), row["lmap"])
        scale = max(best_lmap, key=lambda c: best_lmap[c])
        candidates = [r for r in table if (r["sigma"], r["polarity"]) == scale]
    else:
        candidates = table
    best = max(candidates, key=lambda r: (r[f1_key], r["lmap"], r["threshold"]))
    for row in table:
        row["selected"] = row is best
    chosen = BlobDetector(
        best["sigma"], best["threshold"], best["polarity"], channel, max_points=max_points
    )
    return chosen, table
