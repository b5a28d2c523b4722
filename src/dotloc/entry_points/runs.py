"""Browse training runs and turn them into the paper's tables and plots (offline).

    python src/runs.py                                   # list all runs under logs/
    python src/runs.py encoder=resnet18 pd=true --sort test_lmap
    python src/runs.py report logs/train/multiruns/2026-12-13_10-00-00   # Table 4 + L-AP plot
    python src/runs.py report loss=pdl data=synthetic --out reports/pdl

Filters are ``key=value`` on the run record (data, encoder, loss, pd, stem, status, sweep,
tags, ...). A report groups the runs by configuration minus seed and writes ablation.md /
ablation.csv (mean, std and 95 % interval per row), table4.md and lap_curves.png.

The command line uses argparse, not Hydra: its ``key=value`` filters name fields of the run
records, not options of a config, and it reads the logs without starting a run of its own.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console

from dotloc.errors import ConfigError, DotlocError
from dotloc.reporting.runs import (
    NoRunsError,
    default_report_dir,
    filter_runs,
    find_runs,
    no_runs_message,
    runs_table,
    sort_runs,
    write_report,
)


def parse(argv: list[str]) -> argparse.Namespace:
    """The parsed command line."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("args", nargs="*", help="[report] [DIR] [key=value ...]")
    parser.add_argument("--logs", default="logs", help="root of the run records (default: logs)")
    parser.add_argument("--sort", default=None, help="column to sort by, e.g. test_lmap, best_val, started")
    parser.add_argument("--ascending", action="store_true", help="sort ascending")
    parser.add_argument("--limit", type=int, default=None, help="show at most this many runs")
    parser.add_argument("--out", default=None, help="report directory (default: <DIR>/report for a folder under --logs, else "
                             "<logs>/reports/<DIR's name>)")
    parser.add_argument("--against", default=None,
                        help="report: the reference row, as config key=value pairs (e.g. 'loss=pdl pd=true'); "
                             "every other row gets its paired L-mAP difference with a bootstrap interval")
    parser.add_argument("--ignore", action="append", default=[],
                        help="report: a config key (or subtree) that must not split rows, e.g. an option "
                             "that older runs lack; repeat for several")
    parser.add_argument("--budgets", default=None,
                        help="report: epoch counts, e.g. 10,20,30: would a run of that many epochs order the "
                             "rows as the full runs do (epoch_budget.md, from each run's validation curve)")
    parser.add_argument("--stage", default="test", choices=("test", "test_held_out"),
                        help="report: the test stage to report, test (default) or test_held_out (the synthetic "
                             "set's held-out styles, which training tests beside the first)")
    parser.add_argument("--n-boot", type=int, default=1000, help="report: bootstrap replicates (default 1000)")
    return parser.parse_args(argv)


def parse_budgets(text: str | None) -> list[int]:
    """``--budgets 10,20,30`` as epoch counts ([] without the option)."""
    if not text:
        return []
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ConfigError(f"--budgets {text!r}: give epoch counts separated by commas, e.g. 10,20,30.") from None


def main(argv: list[str] | None = None) -> int:
    """Run the command line (``sys.argv`` when ``argv`` is None); returns the exit status."""
    ns = parse(sys.argv[1:] if argv is None else argv)
    args = list(ns.args)
    report = bool(args) and args[0] == "report"
    if report:
        args = args[1:]
    root = Path(ns.logs)
    if args and "=" not in args[0]:
        root = Path(args.pop(0))
    try:
        try:
            found = find_runs(root, warn=lambda message: print(f"warning: {message}", file=sys.stderr))
        except NoRunsError:
            if report or root != Path(ns.logs):
                raise
            found = []
        if not found and not report and not args:
            print(no_runs_message(root))
            return 0
        runs = sort_runs(filter_runs(found, args), ns.sort, descending=not ns.ascending)
        if ns.limit:
            runs = runs[: ns.limit]
        console = Console()
        if report:
            runs = [r.at_stage(ns.stage) for r in runs]
            out = Path(ns.out) if ns.out else default_report_dir(root, ns.logs)
            paths = write_report(runs, out, against=ns.against, n_boot=ns.n_boot, ignore=ns.ignore,
                                 budgets=parse_budgets(ns.budgets))
            console.print(paths["markdown"].read_text())
            if "budget" in paths:
                console.print(paths["budget"].read_text())
            for kind, path in paths.items():
                console.print(f"{kind}: {path}")
            return 0
        console.print(runs_table(runs, root))
        return 0
    except DotlocError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2


def run() -> None:
    """The console entry point (``dotloc-runs``)."""
    sys.exit(main())
