"""Results tables in Markdown: L-mAP and L-AP at chosen thresholds, one row per method."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from dotloc.evaluation.lap import LapResult
from dotloc.evaluation.scores import SEQUENCE_THRESHOLDS


def lap_table(
    results: Mapping[str, LapResult], thresholds: Sequence[float] = SEQUENCE_THRESHOLDS
) -> str:
    """A Markdown table: one row per named result, L-mAP and L-AP at ``thresholds``."""
    head = "| method | L-mAP | " + " | ".join(f"L-AP@{t}" for t in thresholds) + " |"
    rule = "|---|---:|" + "---:|" * len(thresholds)
    rows = [
        f"| {name} | {r.lmap:.2f} | " + " | ".join(f"{r.ap_at(t):.2f}" for t in thresholds) + " |"
        for name, r in results.items()
    ]
    return "\n".join([head, rule, *rows])
