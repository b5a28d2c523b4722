"""What an evaluation writes and prints: prediction files, metrics.json, CSV tables, the L-AP plot
and a summary table for the console.

Files, in the run's output directory:

- ``predictions/<image stem>_loc.txt``: the toolkit's prediction files (original frame pixels);
- ``metrics.json``: :meth:`EvaluationResult.metrics` (training's format,
  :mod:`dotloc.evaluation.metrics_file`, plus what was evaluated);
- ``per_sequence.csv``: :meth:`EvaluationResult.sequence_rows`;
- ``frames.npz``: GT and predictions of every evaluated frame (:mod:`dotloc.evaluation.frames_file`),
  so that intervals and paired comparisons can be computed later without the model or data;
- ``lap_curve.png``: L-AP against the distance threshold;
- ``blob_tuning.csv``: the blob baseline's tuning grid on the validation split (baseline only).

A full disk is reported as a :class:`~dotloc.errors.DiskFullError` naming the file and the
bytes it needed, any other failed write as a :class:`~dotloc.errors.DataError` naming the file.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from rich.table import Table

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.frames_file import write_frames
from dotloc.evaluation.metrics_file import METRICS_FILE, write_json
from dotloc.evaluation.prediction_files import prediction_path, write_prediction_file
from dotloc.evaluation.results import EvaluationResult
from dotloc.evaluation.scores import Metric, registered
from dotloc.inference.writing import write_text, writing
from dotloc.reporting.plots import plot_lap_curves  # matplotlib is imported when it draws

#: What to do about a full disk under src/eval.py.
OUT_HINT = "Free some space on that disk, or give hydra.run.dir= a folder on another disk."

PREDICTIONS_DIR = "predictions"
#: GT and predictions of every evaluated frame, to bootstrap or pair this evaluation later.
FRAMES_NPZ = "frames.npz"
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
    columns = list(rows[0]) if rows else []
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns)
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _cell(row.get(k)) for k in columns})
    return write_text(path, buffer.getvalue(), OUT_HINT)


def _stem(frame: Frame) -> str:
    """The stem a frame's prediction file is named after: its name, else sequence_frame."""
    return str(frame.name) if frame.name is not None else f"{frame.sequence}_{frame.frame}"


def write_predictions(result: EvaluationResult, out_dir: str | os.PathLike) -> Path:
    """One ``<stem>_loc.txt`` per evaluated image in ``out_dir``; returns the folder.

    Raises:
        DataError: two evaluated images share a stem (their files would overwrite each other).
    """
    out_dir = Path(out_dir)
    seen: dict[str, Frame] = {}
    for frame in result.frames:
        key = _stem(frame).casefold()  # as a case-insensitive disk compares names
        if key in seen:
            other = seen[key]
            raise DataError(
                f"images {other.sequence}/{other.frame} and {frame.sequence}/{frame.frame} share "
                f"the stem {_stem(frame)!r}: their prediction files {_stem(frame)}_loc.txt would "
                f"overwrite each other. Give the images distinct names, or set "
                f"write_predictions=false."
            )
        seen[key] = frame
    with writing(out_dir, hint=OUT_HINT):
        out_dir.mkdir(parents=True, exist_ok=True)
    for frame in result.frames:
        path = prediction_path(out_dir, _stem(frame))
        try:
            write_prediction_file(path, frame.pred)
        except OSError as err:
            rows = np.asarray(frame.pred, dtype=np.float64).reshape(-1, 3).tolist()
            size = sum(len(f"{x!r} {y!r} {c!r}\n") for x, y, c in rows)  # the file's text
            with writing(path, size, OUT_HINT):
                raise err from None
    return out_dir


def write_outputs(
    result: EvaluationResult, out_dir: str | os.PathLike, predictions: bool = True
) -> dict[str, Path]:
    """Write the evaluation's files into ``out_dir`` (see the module docstring).

    Raises:
        ConfigError: ``out_dir`` (or a folder above it) is a file.
        DiskFullError: the disk is full, naming the file and the bytes it needed; another
            failed write is a :class:`~dotloc.errors.DataError` naming the file.
    """
    out_dir = Path(out_dir)
    for path in (out_dir, *out_dir.parents):
        if path.exists() and not path.is_dir():
            raise ConfigError(
                f"output folder {out_dir}: {path} is a file, not a folder; give hydra.run.dir= "
                f"(or out_dir) a folder. The file is left as it is."
            )
    with writing(out_dir, hint=OUT_HINT):
        out_dir.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    if predictions:
        paths["predictions"] = write_predictions(result, out_dir / PREDICTIONS_DIR)
    metrics = result.metrics()
    with writing(out_dir / METRICS_FILE, len(json.dumps(metrics, default=str)), OUT_HINT):
        write_json(out_dir / METRICS_FILE, metrics)
    paths["metrics"] = out_dir / METRICS_FILE
    paths["per_sequence"] = write_csv(out_dir / SEQUENCES_FILE, result.sequence_rows())
    with writing(out_dir / FRAMES_NPZ, hint=OUT_HINT):
        paths["frames"] = write_frames(out_dir / FRAMES_NPZ, result.frames)
    title = f"L-AP vs distance threshold ({result.mode} mode)"
    with writing(out_dir / CURVE_FILE, hint=OUT_HINT):
        curve = plot_lap_curves({result.label: result.curve()}, out_dir / CURVE_FILE, title)
    paths["curve"] = curve
    if result.tuning is not None:
        paths["tuning"] = write_csv(out_dir / TUNING_FILE, result.tuning)
    return paths


def _fmt(value: float, digits: int = 2) -> str:
    return "n/a" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def _shown(m: Metric, value: float) -> str:
    """A metric's value as the console shows it: a count, or a number as metrics.json holds it
    (times 100 for a metric registered with ``percent``)."""
    if m.kind is int:
        return str(int(value))
    return _fmt(100 * value if m.percent else value, m.digits)


def summary_rows(result: EvaluationResult) -> list[tuple[str, str]]:
    """(metric, value) pairs of the console summary: every registered metric under its label
    with its unit (L-AP in %, F1, precision and recall 0-1 as in metrics.json), then what
    the L-AP left out."""
    lap = result.lap
    radius = result.scores.f1_radius
    values = result.values()
    span = f"{min(result.thresholds):g}..{max(result.thresholds):g}" if result.thresholds else ""
    rows = []
    for m in registered():
        name = m.heading(radius, f"τ {span} px" if m.key == "lmap" and span else "")
        rows.append((name, _shown(m, values[m.name(radius)])))
        if m.key == "lmap" and result.interval is not None:
            ci = result.interval
            rows.append((f"L-mAP {100 * ci.level:g} % interval",
                         f"{_fmt(ci.low)} .. {_fmt(ci.high)} ({ci.n_units} {ci.unit}s resampled)"))
        if m.key == "lmap" and result.relative is not None:
            rows.append(("L-mAP (relative τ)", _fmt(result.relative.lmap)))
    cal = result.calibration
    if cal is not None:
        auroc = "n/a" if cal.auroc is None else f"{cal.auroc:.2f}"
        rows.append((
            f"detection at {cal.radius:g} px: recall / precision",
            f"{cal.recall:.3f} / {cal.precision:.3f} (confidence AUROC true vs false {auroc})",
        ))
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
    """A rich table of the main numbers, each labelled with its unit."""
    info = result.info
    where = "/".join(str(info[k]) for k in ("dataset", "split") if info.get(k))
    title = f"{result.label} on {where} ({result.mode} mode)" if where else result.label
    table = Table(title=title)
    table.add_column("metric")
    table.add_column("value", justify="right")
    for name, value in summary_rows(result):
        table.add_row(name, value)
    return table
