"""The run browser's API in one import: find local run records, filter and sort them, list
them, build reports. Each job lives in its own module; this one gathers their public names.

- :mod:`dotloc.reporting.run_records`: :class:`Run`, :func:`find_runs`, :func:`filter_runs`,
  :func:`sort_runs` (``run.json`` / ``metrics.json`` read through :mod:`dotloc.run_files`);
- :mod:`dotloc.reporting.runs_table`: the terminal listing (:func:`runs_table`, :data:`COLUMNS`);
- :mod:`dotloc.reporting.tables`: markdown / CSV, column titles, the paper's Table 4 layout;
- :mod:`dotloc.reporting.seed_groups`: rows of runs grouped by configuration minus seed, with
  each metric's statistics over seeds and paired differences (:func:`seed_rows`);
- :mod:`dotloc.reporting.report`: the report's files (:func:`write_report`).
"""

from __future__ import annotations

from dotloc.reporting.report import SEED_HEADER, default_report_dir, seed_tables, write_report
from dotloc.reporting.run_records import (
    HELD_OUT_LMAP,
    TEST_LMAP,
    NoRunsError,
    Run,
    RunRecordWarning,
    filter_runs,
    find_runs,
    sort_runs,
)
from dotloc.reporting.runs_table import COLUMNS, no_runs_message, runs_rows, runs_table
from dotloc.reporting.seed_groups import SeedRow, paired_seeds, seed_rows
from dotloc.reporting.stability import CURVE_KEYS
from dotloc.reporting.tables import (
    ABLATION_HEADER,
    ablation_table,
    column_name,
    csv_table,
    markdown_table,
)

__all__ = [
    "ABLATION_HEADER", "COLUMNS", "CURVE_KEYS", "HELD_OUT_LMAP", "SEED_HEADER", "TEST_LMAP",
    "NoRunsError", "Run", "RunRecordWarning", "SeedRow", "ablation_table", "column_name",
    "csv_table", "default_report_dir", "filter_runs", "find_runs", "markdown_table",
    "no_runs_message", "paired_seeds", "runs_rows", "runs_table", "seed_rows", "seed_tables",
    "sort_runs", "write_report",
]
