"""Would fewer epochs rank the rows of an ablation the same? (``runs.py report --budgets``)

An ablation preset may train for fewer epochs than the full recipe only if it orders the
rows as the full runs do, on every seed. With a learning-rate schedule that does not depend on
the number of epochs (the authors' per-epoch cosine of the quickstart), a run of ``E`` epochs
is the first ``E`` epochs of a longer run of the same seed, so the longer runs' validation
curves (``epochs.jsonl``) tell what the shorter preset would choose: its checkpoint is the best
validation score within the first ``E`` epochs. This module compares, per seed, the order of
the rows by that score with the order by the full runs' test L-mAP.

The test scores of a shorter preset's checkpoints need their own runs; this is the check by
the score that chooses the checkpoint, which costs nothing once the full runs exist.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dotloc.errors import ConfigError
from dotloc.reporting.seed_groups import SeedSummary, summarise
from dotloc.reporting.stability import read_epochs

#: The budget of "every epoch the runs trained": the full runs' own checkpoint choice, whose
#: agreement with their test order is what a shorter budget can at best match.
ALL = 10**9
#: Schedules whose learning rate at a step does not depend on the run's length (a shorter run
#: is the start of a longer one): the authors' per-epoch cosine, or a constant rate.
LENGTH_FREE_SCHEDULES = ("cosine_epoch", "none", None)


def best_within(rows: Sequence[dict[str, Any]], budget: int, metric: str = "val/lmap") -> float:
    """The best ``metric`` over the epochs 0 .. ``budget`` - 1 of a run's ``epochs.jsonl``
    rows (NaN if none of them has it). A run that stopped earlier gives its best overall."""
    values = [
        float(r[metric])
        for r in rows
        if int(r.get("epoch", -1)) < budget and isinstance(r.get(metric), (int, float)) and math.isfinite(r[metric])
    ]
    return max(values) if values else math.nan


def order(scores: Sequence[float]) -> tuple[int, ...] | None:
    """Indices of ``scores`` from the highest to the lowest; None where two tie or one is NaN
    (no order is decided then)."""
    values = np.asarray(scores, dtype=np.float64)
    if not np.isfinite(values).all() or len(np.unique(values)) < len(values):
        return None
    return tuple(int(i) for i in np.argsort(-values, kind="stable"))


@dataclass(frozen=True)
class BudgetLine:
    """One epoch budget: each row's best validation score within it, over seeds, and on how
    many of the seeds every row shares the rows come in the full runs' test order (a tie is
    no order)."""

    budget: int
    scores: list[SeedSummary]
    agree: int
    n_seeds: int
    mean_order_agrees: bool


def budget_lines(
    groups: Sequence[Sequence[Any]], budgets: Sequence[int], metric: str = "val/lmap", final: str = "test_lmap"
) -> tuple[list[BudgetLine], list[SeedSummary], list[int]]:
    """For runs grouped into rows (``groups``: per row, runs with ``.path``, ``.config`` and
    ``.get(final)``): one :class:`BudgetLine` per budget and a last one for all epochs
    (:data:`ALL`), the rows' ``final`` scores over seeds, and the seeds every row has (the ones
    the order is compared on)."""
    if len(groups) < 2:
        raise ConfigError("--budgets compares the order of rows: the report needs at least two rows.")
    bad = [b for b in budgets if int(b) < 1]
    if bad:
        raise ConfigError(f"--budgets must be positive epoch counts, e.g. 10,20,30; got {bad}.")
    seeded: list[dict[int, Any]] = []
    for runs in groups:
        by_seed: dict[int, Any] = {}
        for run in runs:
            seed = run.config.get("seed", run.record.get("seed"))
            if seed is None:
                raise ConfigError(f"{run.path}: the run's config has no seed; --budgets pairs runs by seed.")
            if int(seed) in by_seed:
                raise ConfigError(f"{by_seed[int(seed)].path} and {run.path} are one row with the same seed {seed}; "
                                  "--budgets pairs one run per seed: move one away or --ignore less.")
            by_seed[int(seed)] = run
        seeded.append(by_seed)
    common = sorted(set.intersection(*(set(s) for s in seeded)))
    curves = [{seed: _curve(run) for seed, run in s.items()} for s in seeded]
    finals = [{seed: _value(run.get(final)) for seed, run in s.items()} for s in seeded]
    final_summaries = [summarise(list(f.values())) for f in finals]
    full_order = {seed: order([f[seed] for f in finals]) for seed in common}
    mean_full = order([s.mean for s in final_summaries])
    lines = []
    for budget in [*budgets, ALL]:
        per_row = [{seed: best_within(c, int(budget), metric) for seed, c in rows.items()} for rows in curves]
        summaries = [summarise(list(v.values())) for v in per_row]
        agree = sum(_same(order([v[seed] for v in per_row]), full_order[seed]) for seed in common)
        lines.append(BudgetLine(int(budget), summaries, int(agree), len(common),
                                _same(order([s.mean for s in summaries]), mean_full)))
    return lines, final_summaries, common


def budget_table(labels: Sequence[str], groups: Sequence[Sequence[Any]], budgets: Sequence[int],
                 metric: str = "val/lmap", final: str = "test_lmap") -> str:
    """Markdown: a line per budget with each row's best ``metric`` within it (mean ± t interval
    half-width over seeds) and the seeds on which the rows' order equals the full runs' order
    by ``final``; the last line gives the full runs' ``final``."""
    lines, finals, common = budget_lines(groups, budgets, metric, final)
    head = ["epochs", *labels, f"same order as the full runs' {final}"]
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for line in lines:
        when = "all epochs" if line.budget == ALL else f"first {line.budget}"
        mean_note = "; means in the same order" if line.mean_order_agrees else "; means in another order"
        out.append(f"| {when} (best {metric}) | " + " | ".join(s.text() for s in line.scores)
                   + f" | {line.agree} of {line.n_seeds} seeds{mean_note} |")
    out.append(f"| full runs ({final}) | " + " | ".join(s.text() for s in finals) + " | - |")
    seeds = ", ".join(str(s) for s in common) or "none"
    text = ("\n".join(out) + f"\n\nOrder compared per seed on the seeds every row has ({seeds}). A budget's "
            f"score is the best {metric} within its first epochs: the checkpoint a preset of that "
            "many epochs would choose, if the learning-rate schedule does not depend on the run's "
            "length.\n")
    tied = sorted({str(_schedule(run)) for runs in groups for run in runs} - {str(s) for s in LENGTH_FREE_SCHEDULES})
    if tied:
        text += (f"\n**Not valid for these runs:** their schedule ({', '.join(tied)}) depends on the run's length, "
                 "so a shorter run is not the start of a longer one; train the shorter preset to compare.\n")
    return text


def _same(a: tuple[int, ...] | None, b: tuple[int, ...] | None) -> bool:
    return a is not None and a == b


def _schedule(run: Any) -> Any:
    scheduler = run.config.get("scheduler")
    return scheduler.get("name", "cosine_epoch") if isinstance(scheduler, dict) else None


def _curve(run: Any) -> list[dict[str, Any]]:
    path = run.path / "epochs.jsonl"
    if not path.is_file():
        raise ConfigError(f"{path} is missing: --budgets reads each run's validation curve from it.")
    return read_epochs(path)


def _value(value: Any) -> float:
    return math.nan if value is None else float(value)
