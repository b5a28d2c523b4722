"""``runs.py report``: the files a report of runs is made of, and where they go by default.

:func:`write_report` writes ``ablation.md`` / ``ablation.csv`` (runs grouped by configuration
minus seed, with intervals: :func:`~dotloc.reporting.seed_groups.seed_rows`), ``table4.md``
(:func:`~dotloc.reporting.tables.ablation_table`), ``lap_curves.png`` and, with epoch budgets,
``epoch_budget.md``. :func:`default_report_dir` keeps a report out of the folders it reads
unless they are the user's own logs: committed records (``results/``) are never overwritten
without ``--out``.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from dotloc.errors import ConfigError
from dotloc.evaluation.scores import reported_keys
from dotloc.reporting.epoch_budget import budget_table
from dotloc.reporting.plots import plot_lap_bands  # matplotlib loads when drawing
from dotloc.reporting.run_records import Run
from dotloc.reporting.seed_groups import SeedRow, seed_rows
from dotloc.reporting.stability import CURVE_KEYS
from dotloc.reporting.tables import ablation_table, column_name, fmt, markdown_table

SEED_HEADER = ("Encoder", "Loss", "PD", "Data", "Config", "n_seeds")
#: The folder under the logs that holds the reports of folders outside it.
REPORTS = "reports"


def default_report_dir(root: str | os.PathLike, logs: str | os.PathLike) -> Path:
    """Where a report of the runs under ``root`` goes without ``--out``: ``<root>/report``
    when ``root`` is a folder inside the logs ``logs`` (a sweep, a run), ``<logs>/reports/latest``
    for the logs themselves, and ``<logs>/reports/<root's name>`` for a folder outside them
    (e.g. committed records under ``results/``, which stay untouched)."""
    root_path, logs_path = Path(root).resolve(), Path(logs).resolve()
    if root_path == logs_path:
        return Path(logs) / REPORTS / "latest"
    if root_path.is_relative_to(logs_path):
        return Path(root) / "report"
    return Path(logs) / REPORTS / (root_path.name or "latest")


def _num(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{value:.4f}" if isinstance(value, float) else str(value)


def seed_tables(rows: Sequence[SeedRow], metrics: Sequence[str] | None = None) -> tuple[str, str]:
    """(markdown, CSV) of :func:`~dotloc.reporting.seed_groups.seed_rows`: ``58.0 ± 2.1 (n=3)``
    cells in markdown; in CSV ``<metric>_mean``, ``_std``, ``_ci_low``, ``_ci_high`` per metric
    and ``n_seeds``."""
    metrics = tuple(reported_keys() if metrics is None else metrics) + CURVE_KEYS
    compare = any(r.vs for r in rows)
    md_head = [*SEED_HEADER, *(column_name(m) for m in metrics)] + (["Δ L-mAP vs reference"] if compare else [])
    lines = ["| " + " | ".join(md_head) + " |", "|" + "|".join("---" for _ in md_head) + "|"]
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    csv_head = list(SEED_HEADER) + [f"{m}_{k}" for m in metrics for k in ("mean", "std", "ci_low", "ci_high")]
    if compare:
        csv_head += ["d_lmap", "d_lmap_ci_low", "d_lmap_ci_high", "significant"]
    writer.writerow(csv_head)
    for row in rows:
        cells = [fmt(v) if not isinstance(v, str) else v for v in row.head()]
        cells += [row.stats[m].text(3 if m.startswith(("f1", "precision", "recall")) else 1) for m in metrics]
        values: list[Any] = list(row.head())
        for m in metrics:
            s = row.stats[m]
            values += [_num(s.mean), _num(s.std), _num(s.ci_low), _num(s.ci_high)]
        if compare:
            vs = row.vs or {}
            if vs.get("reference"):
                cells.append("reference")
            elif vs and math.isfinite(vs["d_lmap"]):
                star = " *" if vs.get("significant") else ""
                paired = f" (seeds {vs['seeds']})" if vs.get("seeds") else ""
                cells.append(f"{vs['d_lmap']:+.1f} [{vs['d_lmap_ci_low']:+.1f}, {vs['d_lmap_ci_high']:+.1f}]{star}{paired}")
            else:
                cells.append("-")
            values += [_num(vs.get("d_lmap")), _num(vs.get("d_lmap_ci_low")), _num(vs.get("d_lmap_ci_high")),
                       vs.get("significant", "")]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
        writer.writerow(values)
    note = ("\nIntervals: 95 % t interval of the mean over seeds; with one seed, a bootstrap over test "
            "sequences (frames when fewer than 10). Δ: paired bootstrap over test images pooled "
            "across seeds; where the two rows have different seeds, on the seeds they share (named); "
            "* the interval excludes 0.\n")
    return "\n".join(lines) + "\n" + note, buffer.getvalue()


def write_report(
    runs: Sequence[Run], out_dir: str | os.PathLike, against: str | None = None, n_boot: int = 1000,
    ignore: Sequence[str] = (), budgets: Sequence[int] = (),
) -> dict[str, Path]:
    """Write ``ablation.md`` / ``ablation.csv`` (runs grouped by configuration minus seed, with
    intervals: :func:`~dotloc.reporting.seed_groups.seed_rows`), ``table4.md`` (the paper's
    encoder x loss x PD layout, seeds averaged: :func:`~dotloc.reporting.tables.ablation_table`)
    and ``lap_curves.png`` (mean L-AP per row with a band over seeds) for ``runs`` into
    ``out_dir``; with ``budgets`` (epoch counts) also ``epoch_budget.md``: whether a run of that
    many epochs would order the rows as the full runs do (:mod:`dotloc.reporting.epoch_budget`).

    Raises:
        ConfigError: no runs.
        DataError: a run's metrics.json has wrong-typed values (named, with the file).
    """
    if not runs:
        raise ConfigError("No runs to report on: check the directory or the filters.")
    for run in runs:
        run.check()
    out = Path(out_dir)
    rows = seed_rows(runs, against=against, n_boot=n_boot, ignore=ignore)
    md, table_csv = seed_tables(rows)
    links = [f"- {r.label} ({r.get('data')}): {r.record['wandb_url']}" for r in runs if r.record.get("wandb_url")]
    if links:
        md += "\nW&B runs:\n" + "\n".join(links) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    paths = {"markdown": out / "ablation.md", "csv": out / "ablation.csv", "table4": out / "table4.md",
             "plot": out / "lap_curves.png"}
    paths["markdown"].write_text(md)
    paths["csv"].write_text(table_csv)
    header, t4 = ablation_table(runs)
    paths["table4"].write_text(markdown_table(header, t4))
    bands = {}
    for row in rows:
        name = " ".join(str(v) for v in row.head()[:4]) + ("" if row.label in ("-", "all runs") else f" {row.label}")
        while name in bands:
            name += "'"
        bands[name] = [r.ap_curve for r in row.runs if r.ap_curve]
    plot_lap_bands(bands, paths["plot"])
    if budgets:
        paths["budget"] = out / "epoch_budget.md"
        paths["budget"].write_text(budget_table(list(bands), [row.runs for row in rows], budgets))
    return paths
