"""One evaluation's numbers: L-AP / L-mAP, F1 at 5 px and counting errors of a set of frames.

:func:`score_frames` scores them (:func:`dotloc.evaluation.scores.score`, as training's
:class:`~dotloc.evaluation.LocalizationMetrics` does); :class:`EvaluationResult` holds the
scores with what was evaluated and gives the ``metrics.json`` document (training's format, plus
what was evaluated), the per-sequence rows and the L-AP curve.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from statistics import fmean
from typing import Any

from dotloc.errors import DataError
from dotloc.evaluation.bootstrap import Interval, Resampling, lmap_interval
from dotloc.evaluation.calibration import DetectionCalibration, score_detections
from dotloc.evaluation.counting import CountErrors, count_errors_by_sequence
from dotloc.evaluation.f1 import MatchCounts, match_counts_by_sequence
from dotloc.evaluation.frames import Frame, check_unique, sort_key
from dotloc.evaluation.lap import LapResult, evaluate_lap
from dotloc.evaluation.metrics_file import metrics_document
from dotloc.evaluation.scores import F1_RADIUS, SEQUENCE_THRESHOLDS, Scores, score

#: The radius (px) of the detection calibration in ``metrics.json`` (the tracker's scale).
CALIBRATION_RADIUS = 10.0


@dataclass
class EvaluationResult:
    """Everything one evaluation computed, and the frames it was computed on.

    ``scores`` holds the frames, the L-AP (at ``thresholds`` and at the reported thresholds,
    per sequence too), the F1 counts and the counting errors; ``lmap`` is the mean over
    ``thresholds`` only. ``relative`` is the L-AP at thresholds relative to the frame size,
    when asked for. ``info`` says what was evaluated (method, source, dataset, split, options);
    ``tuning`` is the blob baseline's tuning table; ``interval`` the L-mAP's bootstrap
    interval once :meth:`add_interval` computed it.
    """

    scores: Scores
    relative: LapResult | None = None
    info: dict[str, Any] = field(default_factory=dict)
    tuning: list[dict[str, Any]] | None = None
    interval: Interval | None = None
    calibration: DetectionCalibration | None = None

    def add_calibration(
        self, radius: float = CALIBRATION_RADIUS, n_boot: int = 1000, level: float = 0.95,
        seed: int = 0,
    ) -> DetectionCalibration:  # fmt: skip
        """Recall and precision at ``radius`` px (intervals over sequences unless ``n_boot`` is
        0) and how the confidences separate TP from FP (:mod:`dotloc.evaluation.calibration`),
        kept in :attr:`calibration` and in ``metrics.json`` (``detection_calibration``)."""
        resampling = Resampling(n_boot=n_boot, level=level, seed=seed) if n_boot > 0 else None
        self.calibration = score_detections(
            self.frames, radius, resampling=resampling, by_sequence=False
        )
        return self.calibration

    def add_interval(self, n_boot: int = 1000, unit: str = "auto", level: float = 0.95, seed: int = 0) -> Interval:
        """The L-mAP's bootstrap interval over test sequences (or frames; see
        :mod:`dotloc.evaluation.bootstrap`), kept in :attr:`interval` and in ``metrics.json``."""
        self.interval = lmap_interval(
            self.frames, self.thresholds, self.mode, unit=unit, n_boot=n_boot, level=level, seed=seed
        )
        return self.interval

    @property
    def frames(self) -> list[Frame]:
        """The evaluated frames (original frame pixels)."""
        return self.scores.frames

    @property
    def mode(self) -> str:
        """The L-AP mode, ``"toolkit"`` or ``"strict"``."""
        return self.scores.mode

    @property
    def thresholds(self) -> tuple[int | float, ...]:
        """The distance thresholds (px) averaged into ``lmap``."""
        return self.scores.thresholds

    @property
    def lap(self) -> LapResult:
        """The L-AP result (pooled and per sequence)."""
        return self.scores.lap

    @property
    def lmap(self) -> float:
        """L-mAP (percent) over ``thresholds``."""
        return self.scores.lmap

    @property
    def f1(self) -> MatchCounts:
        """Match counts at the F1 radius (:data:`~dotloc.evaluation.scores.F1_RADIUS`, 5 px)."""
        return self.scores.f1

    @property
    def counts(self) -> CountErrors:
        """Counting errors (MAE, RMSE, nMAE per image /(gt+1))."""
        return self.scores.counts

    @property
    def ap(self) -> dict[int | float, float]:
        """AP (percent) at each configured threshold."""
        return self.scores.ap

    @property
    def label(self) -> str:
        """A short name of the method for tables and plot legends."""
        return str(self.info.get("label") or self.info.get("method") or "eval")

    def values(self) -> dict[str, Any]:
        """Every registered metric, keyed like :meth:`LocalizationMetrics.compute`, with ``ap``."""
        return self.scores.values()

    def metrics(self) -> dict[str, Any]:
        """The ``metrics.json`` document: training's format, plus what entered the L-AP
        (after the toolkit's skips), the relative-threshold L-AP when computed, and ``run``."""
        doc = metrics_document(self.values(), self.mode, self.scores.f1_radius)
        doc["evaluated"] = {
            "n_frames": self.lap.n_frames,
            "n_gt": self.lap.n_gt,
            "n_pred": self.lap.n_pred,
            "skipped_sequences": [str(s) for s in self.lap.skipped_sequences],
        }
        if self.relative is not None:
            doc["relative"] = {
                "lmap": self.relative.lmap,
                "ap": {f"{100 * t:g}%": v for t, v in self.relative.ap.items()},
            }
        if self.interval is not None:
            pct = f"{100 * self.interval.level:g}"
            doc[f"lmap_ci{pct}"] = [self.interval.low, self.interval.high]
            doc[f"lmap_ci{pct}_bootstrap"] = {
                "unit": self.interval.unit, "n_units": self.interval.n_units, "n_boot": self.interval.n_boot,
                "method": "percentile bootstrap; each replicate draws the units with replacement",
            }
        if self.calibration is not None:
            doc["detection_calibration"] = self.calibration.as_dict()
        doc["run"] = dict(self.info)
        return doc

    def curve(self) -> dict[int | float, float]:
        """L-AP (percent) against the configured thresholds, for :func:`plot_lap_curves`."""
        return self.ap

    def sequence_rows(self) -> list[dict[str, Any]]:
        """One row per sequence: frames, GT points and predictions given, whether the L-AP
        evaluated it (the toolkit skips sequences without detections), its L-mAP and
        AP@10/15/20 (empty when skipped), F1@5 and MAE."""
        radius = self.scores.f1_radius
        f1 = match_counts_by_sequence(self.frames, radius)
        counts = count_errors_by_sequence(self.frames)
        given: dict[Any, list[Frame]] = {}
        for f in self.frames:
            given.setdefault(sort_key(f.sequence), []).append(f)
        rows = []
        for key in sorted(given):
            frames = given[key]
            seq = frames[0].sequence
            summary = self.lap.sequences.get(seq)
            evaluated = summary is not None and summary.evaluated and summary.ap is not None
            row: dict[str, Any] = {
                "sequence": seq,
                "n_frames": len(frames),
                "n_gt": sum(len(f.gt) for f in frames),
                "n_pred": sum(len(f.pred) for f in frames),
                "evaluated": evaluated,
                "lmap": fmean(summary.ap[t] for t in self.thresholds)
                if evaluated
                else None,
            }
            for t in SEQUENCE_THRESHOLDS:
                row[f"ap@{t}"] = summary.ap[t] if evaluated else None
            row[f"f1@{radius:g}"] = f1[seq].f1
            row["mae"] = counts[seq].mae
            rows.append(row)
        return rows


def score_frames(
    frames: Iterable[Frame],
    thresholds: Sequence[float] | None = None,
    mode: str = "toolkit",
    relative: bool = False,
    info: dict[str, Any] | None = None,
) -> EvaluationResult:
    """L-AP / L-mAP at ``thresholds`` (pixels, default 1..25), F1 / precision / recall at 5 px
    and MAE / RMSE / nMAE (per image, /(gt+1)) of ``frames`` (original frame pixels).

    ``relative=True`` also computes the L-AP at the toolkit's relative thresholds (fractions of
    each frame's shorter side; the frames need ``image_size``).

    Raises:
        DataError: there are no frames, or a (sequence, frame) pair appears twice.
    """
    frames = check_unique(frames)
    if not frames:
        raise DataError("No images to evaluate (the split is empty, or every image was skipped).")
    scores = score(frames, thresholds, mode, F1_RADIUS, per_sequence=True)
    rel = evaluate_lap(frames, mode=mode, relative=True) if relative else None
    return EvaluationResult(scores=scores, relative=rel, info=dict(info or {}))
