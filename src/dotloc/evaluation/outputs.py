"""What an evaluation writes and prints: prediction files, metrics.json, CSV tables, the L-AP plot
and a summary table for the console.

Files, in the run's output directory:

- ``predictions/<image stem>_loc.txt``: the toolkit's prediction files (original frame pixels);
- ``metrics.json``: :meth:`EvaluationResult.metrics` (training's format plus what was evaluated);
- ``per_sequence.csv``: :meth:`EvaluationResult.sequence_rows`;
- ``lap_curve.png``: L-AP against the distance threshold;
- ``blob_tuning.csv``: the blob baseline's tuning grid on the validation split (baseline only).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rich.table import Table

from dotloc.evaluation.prediction_files import prediction_path, write_prediction_file
from dotloc.evaluation.results import F1_RADIUS, REPORTED_THRESHOLDS, EvaluationResult

PREDICTIONS_DIR = "predictions"
METRICS_FILE = "metrics.json"
SEQUENCES_FILE = "per_sequence.csv"
CURVE_FILE = "lap_curve.png"
TUNING_FILE = "blob_tuning.csv"


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return value


def write_csv(path: str | os.PathLike, rows: Sequence[dict[str, Any]]) -> Path:
    """Write dict rows as CSV (columns of the first row; None and NaN as empty cells)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = list(rows[0]) if rows else []
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k)) for k in columns})
    return path


def write_predictions(result: EvaluationResult, out_dir: str | os.PathLike) -> Path:
    """One ``<stem>_loc.txt`` per evaluated image in ``out_dir``; returns the folder."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for frame in result.frames:
        write_prediction_file(prediction_path(out_dir, str(frame.name)), frame.pred)
    return out_dir


def write_outputs(
    result: EvaluationResult, out_dir: str | os.PathLike, predictions: bool = True
) -> dict[str, Path]:
    """Write the evaluation's files into ``out_dir`` (see the module docstring)."""
    from dotloc.reporting.plots import plot_lap_curves
    from dotloc.training.records import write_json

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    if predictions:
        paths["predictions"] = write_predictions(result, out_dir / PREDICTIONS_DIR)
    write_json(out_dir / METRICS_FILE, result.metrics())
    paths["metrics"] = out_dir / METRICS_FILE
    paths["per_sequence"] = write_csv(out_dir / SEQUENCES_FILE, result.sequence_rows())
    title = f"L-AP vs distance threshold ({result.mode} mode)"
    paths["curve"] = plot_lap_curves({result.label: result.curve()}, out_dir / CURVE_FILE, title)
    if result.tuning is not None:
        paths["tuning"] = write_csv(out_dir / TUNING_FILE, result.tuning)
    return paths


def _fmt(value: float, digits: int = 2) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def summary_rows(result: EvaluationResult) -> list[tuple[str, str]]:
    """(metric, value) pairs of the console summary."""
    lap = result.lap
    r = f"{F1_RADIUS:g}"
    span = f"{min(result.thresholds):g}..{max(result.thresholds):g}" if result.thresholds else ""
    rows = [(f"L-mAP (τ {span} px)", _fmt(result.lmap))]
    rows += [(f"L-AP@{t}", _fmt(lap.ap_at(t))) for t in REPORTED_THRESHOLDS]
    if result.relative is not None:
        rows.append(("L-mAP (relative τ)", _fmt(result.relative.lmap)))
    rows += [
        (f"F1@{r}", _fmt(100 * result.f1.f1)),
        (f"precision@{r}", _fmt(100 * result.f1.precision)),
        (f"recall@{r}", _fmt(100 * result.f1.recall)),
        ("MAE", _fmt(result.counts.mae)),
        ("RMSE", _fmt(result.counts.rmse)),
        ("nMAE", _fmt(result.counts.nmae, 4)),
        ("images", str(len(result.frames))),
        ("GT points", str(lap.n_gt_total)),
        ("predictions", str(lap.n_pred_total)),
    ]
    if lap.n_frames != lap.n_frames_total or lap.n_pred != lap.n_pred_total:
        rows.append(
            ("entered the L-AP", f"{lap.n_frames} images, {lap.n_gt} GT, {lap.n_pred} predictions")
        )
    if lap.skipped_sequences:
        shown = ", ".join(str(s) for s in lap.skipped_sequences[:8])
        more = ", ..." if len(lap.skipped_sequences) > 8 else ""
        rows.append(("skipped sequences", f"{len(lap.skipped_sequences)} ({shown}{more})"))
    return rows


def summary_table(result: EvaluationResult) -> Table:
    """A rich table of the main numbers (F1, precision and recall in percent)."""
    info = result.info
    where = "/".join(str(info[k]) for k in ("dataset", "split") if info.get(k))
    title = f"{result.label} on {where} ({result.mode} mode)" if where else result.label
    table = Table(title=title)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for name, value in summary_rows(result):
        table.add_row(name, value)
    return table
