"""Tables of runs as text: cell formatting, markdown and CSV, column titles, and the paper's
Table 4 layout (one row per encoder x loss x PD, seeds averaged)."""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from typing import Any

from dotloc.evaluation.scores import lookup, reported_keys
from dotloc.reporting.run_records import HELD_OUT_LMAP, TEST_LMAP, Run

ABLATION_HEADER = ("Encoder", "Loss", "PD")
#: Titles of the columns that are not registered metrics.
TITLES = {
    "val_std_last10": "val std (last 10 ep.)",
    "epochs_to_90": "epochs to 90 %",
    HELD_OUT_LMAP: "held-out L-mAP",
}


def fmt(value: Any) -> str:
    """A cell's text: ``-`` for nothing, yes/no, two decimals, millions as ``14.4M``."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.2f}"
    if isinstance(value, int) and value > 100_000:
        return f"{value / 1e6:.1f}M"
    return str(value)


def column_name(key: str) -> str:
    """A metric's column title: its registered label (``L-mAP``, ``F1@5``), ``L-AP@T``, or the key."""
    if key in TITLES:
        return TITLES[key]
    found = lookup("lmap" if key == TEST_LMAP else key)
    if found is not None:
        return found.title()
    return f"L-AP@{key[3:]}" if key.startswith("ap@") else key


def ablation_table(runs: Sequence[Run], metrics: Sequence[str] | None = None) -> tuple[list[str], list[list[Any]]]:
    """The paper's Table 4 layout: one row per encoder x loss x PD, metric columns per dataset.

    ``metrics`` default to the registry's reported metrics
    (:func:`~dotloc.evaluation.scores.reported_keys`: L-mAP, L-AP@5, L-AP@10, F1@5, MAE).
    Several runs of one cell (seeds) are averaged. Returns ``(header, rows)`` with numbers.
    """
    metrics = tuple(reported_keys() if metrics is None else metrics)
    datasets = sorted({str(r.get("data")) for r in runs})
    cells: dict[tuple, dict[str, list[float]]] = {}
    for r in runs:
        key = (str(r.get("encoder")), str(r.get("loss")).upper(), "yes" if r.get("pd") else "no")
        for m in metrics:
            value = r.get(m)
            if value is not None:
                cells.setdefault(key, {}).setdefault(f"{r.get('data')}:{m}", []).append(float(value))
    header = list(ABLATION_HEADER) + [f"{d} {column_name(m)}" for d in datasets for m in metrics]
    order = {"MSE": 0, "PDL": 1}
    rows = []
    for key in sorted(cells, key=lambda k: (k[0], order.get(k[1], 2), k[2])):
        values = cells[key]
        row: list[Any] = list(key)
        for d in datasets:
            for m in metrics:
                vals = values.get(f"{d}:{m}")
                row.append(sum(vals) / len(vals) if vals else None)
        rows.append(row)
    return header, rows


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """A GitHub markdown table (numbers with two decimals)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(fmt(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def csv_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """The same table as CSV text."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if v is None else (f"{v:.4f}" if isinstance(v, float) else v) for v in row])
    return buffer.getvalue()
