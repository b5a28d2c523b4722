"""Results tables in Markdown: L-mAP and L-AP at chosen thresholds, one row per method."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from dotloc.evaluation.lap import LapResult


def lap_table(results: Mapping[str, LapResult], thresholds: Sequence[float] = (10, 15, 20)) -> str:
    """A Markdown table: one row per named result, L-mAP and L-AP at ``thresholds``."""
    head = "| method | L-mAP | " + " | ".join(f"L-AP@{t}" for t in thresholds) + " |"
    rule = "|---|---:|" + "---:|" * len(thresholds)
    rows = [
        f"| {name} | {r.lmap:.2f} | " + " | ".join(f"{r.ap_at(t):.2f}" for t in thresholds) + " |"
        for name, r in results.items()
    ]
    return "\n".join([head, rule, *rows])
