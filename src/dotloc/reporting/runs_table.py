"""The run browser's listing (``python src/runs.py``): one line per run in an 80-column terminal.

:data:`LIST_COLUMNS` are what fits: the run's folder (its end, where the time stamp and job
number are), data, encoder, loss, PD, epochs, the test L-mAP, the held-out test's L-mAP
(``metrics.json``'s ``test_held_out``) and the status. Cells never wrap; a long one ends in
an ellipsis. :data:`COLUMNS` are every column a run has, for :func:`runs_rows` (notebooks,
``--sort`` keys).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rich import box
from rich.table import Table

from dotloc.evaluation.scores import SEQUENCE_THRESHOLDS
from dotloc.reporting.run_records import HELD_OUT_LMAP, TEST_LMAP, Run
from dotloc.reporting.tables import fmt

#: Every column of a run: the record, the test L-mAPs and the paper's L-AP columns.
COLUMNS = (
    "started", "data", "encoder", "loss", "pd", "epochs", "best_val", TEST_LMAP, HELD_OUT_LMAP,
    *(f"ap@{t}" for t in SEQUENCE_THRESHOLDS), "params", "status", "path",
)
#: The listing's columns: title and the most characters shown (a longer cell ends in "…").
#: With one space between them they add up to 80.
LIST_COLUMNS = {
    "run": ("run", 20), "data": ("data", 9), "encoder": ("encoder", 9), "loss": ("loss", 4),
    "pd": ("PD", 3), "epochs": ("ep", 3), TEST_LMAP: ("test", 5), HELD_OUT_LMAP: ("held-out", 8),
    "status": ("status", 11),
}
NUMBERS = {"epochs", TEST_LMAP, HELD_OUT_LMAP}


def runs_rows(runs: Sequence[Run], columns: Sequence[str] = COLUMNS) -> list[list[str]]:
    """Formatted table rows of ``runs``."""
    return [[fmt(r.get(c)) for c in columns] for r in runs]


def run_name(run: Run, root: str | Path, width: int = LIST_COLUMNS["run"][1]) -> str:
    """The run's folder relative to ``root`` (its own name when it is ``root``), cut to its
    last ``width`` characters behind an ellipsis."""
    try:
        name = run.path.resolve().relative_to(Path(root).resolve()).as_posix()
    except ValueError:
        name = run.path.as_posix()
    name = name if name not in ("", ".") else run.path.resolve().name
    return name if len(name) <= width else "…" + name[-(width - 1):]


def count(n: int, noun: str = "run") -> str:
    """``1 run``, ``2 runs``, ``0 runs``."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


def runs_table(runs: Sequence[Run], root: str | Path) -> Table:
    """A rich table of ``runs`` found under ``root`` that fits 80 columns: no cell wraps."""
    table = Table(
        title=f"{count(len(runs))} under {root}", box=box.SIMPLE_HEAD, pad_edge=False,
        padding=0, show_edge=False, title_justify="left", caption_justify="left",
        caption="test, held-out: L-mAP (%) on the test split and on the held-out styles",
    )
    for key, (title, width) in LIST_COLUMNS.items():
        table.add_column(title, no_wrap=True, overflow="ellipsis", max_width=width,
                         justify="right" if key in NUMBERS else "left")
    for run in runs:
        table.add_row(*(run_name(run, root) if key == "run" else fmt(run.get(key)) for key in LIST_COLUMNS))
    return table


def no_runs_message(root: str | Path) -> str:
    """What the browser says when ``root`` holds no run yet, with the command that makes one."""
    return (
        f"No runs yet under {root}. Train one (a few minutes on a CPU):\n"
        "    python src/train.py experiment=quickstart\n"
        "then list it with `python src/runs.py`, or point the browser at another folder: "
        "`python src/runs.py DIR` (or --logs DIR)."
    )
