"""One evaluation's numbers: L-AP / L-mAP, F1 at 5 px and counting errors of a set of frames.

:func:`score_frames` computes them; :class:`EvaluationResult` holds them with the frames and
gives the ``metrics.json`` document (the format training writes, plus what was evaluated), the
per-sequence rows and the L-AP curve.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dotloc.errors import DataError
from dotloc.evaluation.counting import CountErrors, count_errors_by_sequence, frame_count_errors
from dotloc.evaluation.f1 import MatchCounts, frame_match_counts, match_counts_by_sequence
from dotloc.evaluation.frames import Frame, check_unique, sort_key
from dotloc.evaluation.lap import DEFAULT_THRESHOLDS, LapResult, evaluate_lap

F1_RADIUS = 5.0
#: AP reported in the summary table beside L-mAP (evaluated even when not among the thresholds).
REPORTED_THRESHOLDS = (5, 10, 15, 20)
#: AP columns of the per-sequence table.
SEQUENCE_THRESHOLDS = (10, 15, 20)


def _number(t: float) -> int | float:
    return int(t) if float(t).is_integer() else float(t)


@dataclass
class EvaluationResult:
    """Everything one evaluation computed, and the frames it was computed on.

    ``lap`` holds AP at ``thresholds`` and at :data:`REPORTED_THRESHOLDS` (per sequence too);
    ``lmap`` is the mean over ``thresholds`` only. ``relative`` is the L-AP at thresholds
    relative to the frame size, when asked for. ``info`` says what was evaluated (method,
    source, dataset, split, options); ``tuning`` is the blob baseline's tuning table.
    """

    frames: list[Frame]
    mode: str
    thresholds: tuple[int | float, ...]
    lap: LapResult
    lmap: float
    f1: MatchCounts
    counts: CountErrors
    relative: LapResult | None = None
    info: dict[str, Any] = field(default_factory=dict)
    tuning: list[dict[str, Any]] | None = None

    @property
    def ap(self) -> dict[int | float, float]:
        """AP (percent) at each configured threshold."""
        return {t: self.lap.ap_at(t) for t in self.thresholds}

    @property
    def label(self) -> str:
        """A short name of the method for tables and plot legends."""
        return str(self.info.get("label") or self.info.get("method") or "eval")

    def values(self) -> dict[str, Any]:
        """Flat metric values, keyed like :class:`~dotloc.evaluation.LocalizationMetrics`."""
        r = f"{F1_RADIUS:g}"
        out: dict[str, Any] = {"lmap": self.lmap, "ap": self.ap}
        out.update({f"ap@{t}": self.lap.ap_at(t) for t in REPORTED_THRESHOLDS})
        out.update(
            {
                f"f1@{r}": self.f1.f1,
                f"precision@{r}": self.f1.precision,
                f"recall@{r}": self.f1.recall,
                "mae": self.counts.mae,
                "rmse": self.counts.rmse,
                "nmae": self.counts.nmae,
                "n_images": len(self.frames),
                "n_gt": self.lap.n_gt_total,
                "n_pred": self.lap.n_pred_total,
            }
        )
        return out

    def metrics(self) -> dict[str, Any]:
        """The ``metrics.json`` document: training's format, plus what entered the L-AP
        (after the toolkit's skips), the relative-threshold L-AP when computed, and ``run``."""
        from dotloc.training.records import metrics_document

        doc = metrics_document(self.values(), self.mode)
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
        doc["run"] = dict(self.info)
        return doc

    def curve(self) -> dict[int | float, float]:
        """L-AP (percent) against the configured thresholds, for :func:`plot_lap_curves`."""
        return self.ap

    def sequence_rows(self) -> list[dict[str, Any]]:
        """One row per sequence: frames, GT points and predictions given, whether the L-AP
        evaluated it (the toolkit skips sequences without detections), its L-mAP and
        AP@10/15/20 (empty when skipped), F1@5 and MAE."""
        f1 = match_counts_by_sequence(self.frames, F1_RADIUS)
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
                "lmap": float(np.mean([summary.ap[t] for t in self.thresholds]))
                if evaluated
                else None,
            }
            for t in SEQUENCE_THRESHOLDS:
                row[f"ap@{t}"] = summary.ap[t] if evaluated else None
            row[f"f1@{F1_RADIUS:g}"] = f1[seq].f1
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
    and MAE / RMSE / nMAE of ``frames`` (original frame pixels).

    ``relative=True`` also computes the L-AP at the toolkit's relative thresholds (fractions of
    each frame's shorter side; the frames need ``image_size``).
    """
    frames = check_unique(frames)
    if not frames:
        raise DataError("No images to evaluate (the split is empty, or every image was skipped).")
    chosen = tuple(_number(t) for t in (DEFAULT_THRESHOLDS if thresholds is None else thresholds))
    wanted = tuple(dict.fromkeys([*chosen, *REPORTED_THRESHOLDS]))
    lap = evaluate_lap(frames, thresholds=wanted, mode=mode, per_sequence=True)
    chosen = tuple(t for t in lap.thresholds if t in set(chosen))
    rel = evaluate_lap(frames, mode=mode, relative=True) if relative else None
    return EvaluationResult(
        frames=frames,
        mode=mode,
        thresholds=chosen,
        lap=lap,
        lmap=float(np.mean([lap.ap_at(t) for t in chosen])),
        f1=frame_match_counts(frames, F1_RADIUS),
        counts=frame_count_errors(frames),
        relative=rel,
        info=dict(info or {}),
    )
