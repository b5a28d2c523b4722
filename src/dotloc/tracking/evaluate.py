"""One tracking evaluation: TrackEval's scores, T-AP / T-mAP and flight counts, in one report.

:func:`evaluate_tracks` returns the ``metrics.json`` dictionary and one row per sequence;
:func:`write_report` writes them (``metrics.json``, ``per_sequence.csv``).
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dotloc.tracking.count_errors import count_breakdown
from dotloc.tracking.counts import flight_count_metrics, flow_metrics
from dotloc.tracking.mot import BOX_SIZE, TrackSet
from dotloc.tracking.tap import TAP_DISTANCE, TAP_THRESHOLDS, track_ap
from dotloc.tracking.trackeval_metrics import run_trackeval

PER_SEQUENCE_FIELDS = (
    "sequence",
    "n_frames",
    "gt_ids",
    "pred_ids",
    "count_error",
    "hota",
    "hota0",
    "deta",
    "assa",
    "mota",
    "idf1",
    "idsw",
    "gt_dets",
    "dets",
    "t_map",
    "false_ids",  # the count error in parts (tracking.count_errors), after the older columns
    "split_ids",
    "lost_gt_ids",
)


@dataclass
class TrackingReport:
    """``metrics`` (what metrics.json holds) and one dict per sequence."""

    metrics: dict[str, float | int | str]
    per_sequence: list[dict[str, float | int | str]]


def evaluate_tracks(
    gt: list[TrackSet],
    tracks: list[TrackSet],
    threshold: float = 0.5,
    box_size: float = BOX_SIZE,
    tap_thresholds: tuple[float, ...] = TAP_THRESHOLDS,
    tap_distance: float = TAP_DISTANCE,
    tap_n_frames: int | None = None,
) -> TrackingReport:
    """Score ``tracks`` against ``gt`` (same sequences in the same order)."""
    per_seq, combined = run_trackeval(gt, tracks, threshold, box_size)
    tap = track_ap(gt, tracks, tap_thresholds, tap_distance, tap_n_frames)
    counts = flight_count_metrics(
        [s.gt_ids for s in per_seq], [s.pred_ids for s in per_seq], [g.length for g in gt]
    )
    n_gt_ids = int(sum(s.gt_ids for s in per_seq))
    parts = [count_breakdown(g, t, threshold, box_size).as_dict() for g, t in zip(gt, tracks, strict=True)]
    metrics: dict[str, float | int | str] = {
        "hota": combined.hota,
        "deta": combined.deta,
        "assa": combined.assa,
        "loca": combined.loca,
        "mota": combined.mota,
        "motp": combined.motp,
        "idf1": combined.idf1,
        "idsw": combined.idsw,
        "idsw_per_100_gt_ids": 100.0 * combined.idsw / n_gt_ids if n_gt_ids else math.nan,
        "hota0_seq_mean": float(np.mean([s.hota0 for s in per_seq])),
        "mota_seq_mean": float(np.mean([s.mota for s in per_seq])),
        "idf1_seq_mean": float(np.mean([s.idf1 for s in per_seq])),
        **counts,
        # the count error in parts: pred ids - GT ids = false + split - lost (tracking.count_errors)
        **{k: int(sum(p[k] for p in parts)) for k in ("false_ids", "split_ids", "lost_gt_ids")},
        **flow_metrics([g.rows for g in gt], [t.rows for t in tracks], [g.length for g in gt]),
        **tap.as_dict(),
        "n_sequences": len(gt),
        "n_frames": int(sum(g.length for g in gt)),
        "n_gt_ids": n_gt_ids,
        "n_pred_ids": int(sum(s.pred_ids for s in per_seq)),
        "gt_dets": combined.gt_dets,
        "dets": combined.dets,
        "trackeval_threshold": float(threshold),
        "box_size": float(box_size),
        "tap_distance": float(tap_distance),
    }
    rows = []
    for g, t, s, part in zip(gt, tracks, per_seq, parts, strict=True):
        one = track_ap([g], [t], tap_thresholds, tap_distance, tap_n_frames)
        rows.append(
            {
                "sequence": g.name,
                "n_frames": g.length,
                "gt_ids": s.gt_ids,
                "pred_ids": s.pred_ids,
                "count_error": s.pred_ids - s.gt_ids,
                **part,
                "hota": s.hota,
                "hota0": s.hota0,
                "deta": s.deta,
                "assa": s.assa,
                "mota": s.mota,
                "idf1": s.idf1,
                "idsw": s.idsw,
                "gt_dets": s.gt_dets,
                "dets": s.dets,
                "t_map": one.t_map,
            }
        )
    return TrackingReport(metrics, rows)


def _json_value(value: object) -> object:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_report(report: TrackingReport, out_dir: str | os.PathLike) -> dict[str, Path]:
    """``metrics.json`` (NaN written as null) and ``per_sequence.csv`` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    metrics_path = out / "metrics.json"
    metrics_path.write_text(
        json.dumps({k: _json_value(v) for k, v in report.metrics.items()}, indent=2) + "\n",
        encoding="utf-8",
    )
    csv_path = out / "per_sequence.csv"
    with open(csv_path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=PER_SEQUENCE_FIELDS)
        writer.writeheader()
        for row in report.per_sequence:
            writer.writerow(
                {k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in row.items()}
            )
    return {"metrics_json": metrics_path, "per_sequence_csv": csv_path}


__all__ = ["TrackingReport", "evaluate_tracks", "write_report"]
