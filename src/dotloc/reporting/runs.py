"""The run browser's API: find local run records, filter and sort them, build reports.

A run is a directory holding ``run.json`` (see :mod:`dotloc.training.records`), possibly with
``metrics.json`` (final test metrics) and ``epochs.jsonl``. Everything here works offline; runs
that were synced to W&B carry their link.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dotloc.errors import ConfigError
from dotloc.evaluation.bootstrap import lmap_interval, paired_difference
from dotloc.evaluation.frames_file import frames_file_name, read_frames
from dotloc.evaluation.scores import SEQUENCE_THRESHOLDS, lookup, reported_keys
from dotloc.reporting.epoch_budget import budget_table
from dotloc.reporting.plots import plot_lap_bands  # matplotlib loads when drawing
from dotloc.reporting.seed_groups import SeedSummary, group_runs, matches, summarise
from dotloc.reporting.stability import curve_stats, read_epochs

#: Validation-curve columns of the report: std of val L-mAP over the last 10 epochs, epochs to
#: 90 % of the best (:mod:`dotloc.reporting.stability`).
CURVE_KEYS = ("val_std_last10", "epochs_to_90")
#: The listing's name of the test L-mAP (``lmap`` in metrics.json).
TEST_LMAP = "test_lmap"
#: The run listing's columns: the record, the test L-mAP and the paper's L-AP columns.
COLUMNS = (
    "started", "data", "encoder", "loss", "pd", "epochs", "best_val",
    TEST_LMAP, *(f"ap@{t}" for t in SEQUENCE_THRESHOLDS), "params", "status", "path",
)


@dataclass
class Run:
    """One training run's record."""

    path: Path
    record: dict[str, Any]
    metrics: dict[str, Any] = field(default_factory=dict)
    #: the test stage the metrics and frames are of: ``test``, or ``test_held_out`` (the
    #: synthetic set's held-out styles, tested beside the first)
    stage: str = "test"

    def at_stage(self, stage: str) -> Run:
        """This run with the metrics and frames of test stage ``stage`` (a ConfigError naming
        the run if it has none)."""
        if stage == self.stage:
            return self
        held = self.metrics.get(stage) if stage != "test" else None
        if stage != "test" and not isinstance(held, dict):
            raise ConfigError(
                f"{self.path}: metrics.json has no {stage!r} results (a run trained before held-out "
                f"testing, or not on the synthetic set); test its checkpoint with src/eval.py "
                f"data.test_styles=held_out, or leave --stage out."
            )
        record = dict(self.record)
        record["test"] = self.record.get(stage) if stage != "test" else self.record.get("test")
        return Run(self.path, record, dict(held or {}), stage)

    def get(self, key: str) -> Any:
        """A column value: ``path``, a metric of the test (``test_lmap`` or any registered
        metric, ``ap@T`` from the AP curve: from metrics.json, else the record's test
        summary), else a record field, else a metrics.json entry."""
        if key == "path":
            return str(self.path)
        if key in CURVE_KEYS:  # from epochs.jsonl (dotloc.reporting.stability)
            path = self.path / "epochs.jsonl"
            value = curve_stats(read_epochs(path), self.record.get("monitor") or "val/lmap")[key] if path.is_file() else None
            return None if value is None or math.isnan(value) else value
        if key == TEST_LMAP:
            key = "lmap"
        test = self.record.get("test")
        test = test if isinstance(test, dict) else {}
        if key.startswith("ap@"):
            ap = self.metrics.get("ap")
            ap = ap if isinstance(ap, dict) else {}
            return ap.get(key[3:], self.metrics.get(key, test.get(key)))
        if lookup(key) is not None:
            return self.metrics.get(key, test.get(key))
        if key in self.metrics and key not in self.record:
            return self.metrics[key]
        return self.record.get(key)

    @property
    def checkpoint(self) -> Path | None:
        """The run's best checkpoint, else its last one, else None."""
        for key in ("best_ckpt", "last_ckpt"):
            value = self.record.get(key)
            if value:
                path = Path(value)
                if not path.is_absolute() and not path.exists():
                    path = self.path / "checkpoints" / path.name
                if path.is_file():
                    return path
        found = sorted((self.path / "checkpoints").glob("best-*.ckpt")) or sorted((self.path / "checkpoints").glob("last*.ckpt"))
        return found[-1] if found else None

    @property
    def config(self) -> dict[str, Any]:
        """The run's resolved config (``config.yaml``), {} when the record has none."""
        path = self.path / "config.yaml"
        if not path.is_file():
            return {}
        try:
            value = yaml.safe_load(path.read_text(encoding="utf-8"))
        except (OSError, yaml.YAMLError) as err:
            raise ConfigError(f"{path} cannot be read as YAML ({err}); fix or remove the file.") from None
        return value if isinstance(value, dict) else {}

    def frames(self, stage: str | None = None) -> list | None:
        """The test frames (GT and predictions) the run recorded for ``stage`` (default: the
        run's :attr:`stage`), or None if it has none."""
        path = self.path / frames_file_name(stage or self.stage)
        return read_frames(path) if path.is_file() else None

    @property
    def ap_curve(self) -> dict[str, float]:
        """AP (percent) per distance threshold from the test metrics."""
        return dict(self.metrics.get("ap") or {})

    @property
    def label(self) -> str:
        pd = "PD" if self.record.get("pd") else self.record.get("stem", "?")
        return f"{self.record.get('encoder', '?')} {str(self.record.get('loss', '?')).upper()} {pd}"


def find_runs(root: str | os.PathLike, warn: Callable[[str], None] | None = None) -> list[Run]:
    """All runs below ``root`` (a log directory, a multirun directory or one run directory).

    A ``run.json`` that cannot be read (not JSON, not an object, unreadable) is skipped, and a
    ``metrics.json`` that cannot be read is left out of its run, each with a message naming the
    file passed to ``warn`` (default: :func:`warnings.warn`); the other runs are listed.
    """
    root = Path(root).expanduser()
    if not root.exists():
        raise ConfigError(f"No such directory: {root}. Runs are recorded under logs/ (paths.log_dir).")
    if warn is None:
        warn = _warn
    runs = []
    for record_path in sorted(root.rglob("run.json")):
        record, problem = _read_object(record_path)
        if problem:
            warn(f"{record_path} {problem}; skipped that run (fix or remove the file).")
            continue
        metrics_path = record_path.with_name("metrics.json")
        metrics: dict[str, Any] = {}
        if metrics_path.is_file():
            metrics, problem = _read_object(metrics_path)
            if problem:
                warn(f"{metrics_path} {problem}; listed the run without its test metrics.")
        runs.append(Run(record_path.parent, record, metrics))
    return runs


def _warn(message: str) -> None:
    warnings.warn(message, RunRecordWarning, stacklevel=3)


class RunRecordWarning(UserWarning):
    """A run record or metrics file that could not be read (the run browser goes on without it)."""


def _read_object(path: Path) -> tuple[dict[str, Any], str | None]:
    """The JSON object in ``path``, or ({}, what is wrong with it)."""
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        return {}, f"cannot be read as JSON ({err})"
    if not isinstance(value, dict):
        return {}, f"holds a JSON {type(value).__name__}, not an object"
    return value, None


def _matches(value: Any, wanted: str) -> bool:
    if isinstance(value, bool):
        return str(value).lower() == wanted.lower()
    if isinstance(value, (list, tuple)):
        return wanted in [str(v) for v in value]
    return str(value) == wanted


def filter_runs(runs: Iterable[Run], filters: Sequence[str]) -> list[Run]:
    """Runs matching every ``key=value`` filter (e.g. ``encoder=resnet18``, ``pd=true``, ``tags=x``)."""
    parsed = []
    for item in filters:
        if "=" not in item:
            raise ConfigError(f"Filter {item!r} must look like key=value (e.g. encoder=mit_b2, loss=pdl).")
        key, value = item.split("=", 1)
        parsed.append((key, value))
    return [r for r in runs if all(_matches(r.get(k), v) for k, v in parsed)]


def sort_runs(runs: list[Run], key: str | None, descending: bool = True) -> list[Run]:
    """Runs sorted by a column; missing values last."""
    if not key:
        return sorted(runs, key=lambda r: str(r.get("started") or ""), reverse=True)
    present = [r for r in runs if r.get(key) is not None]
    missing = [r for r in runs if r.get(key) is None]
    return sorted(present, key=lambda r: _sort_key(r.get(key)), reverse=descending) + missing


def _sort_key(value: Any) -> tuple[int, Any]:
    """Numbers by value, then anything else by its text (a hand-edited record may mix them)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (1, float(value))
    return (0, str(value))


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.2f}"
    if isinstance(value, int) and value > 100_000:
        return f"{value / 1e6:.1f}M"
    return str(value)


def runs_rows(runs: Sequence[Run], columns: Sequence[str] = COLUMNS) -> list[list[str]]:
    """Formatted table rows of ``runs``."""
    return [[_fmt(r.get(c)) for c in columns] for r in runs]


ABLATION_HEADER = ("Encoder", "Loss", "PD")


def column_name(key: str) -> str:
    """A metric's column title: its registered label (``L-mAP``, ``F1@5``), ``L-AP@T``, or the key."""
    if key in CURVE_KEYS:
        return {"val_std_last10": "val std (last 10 ep.)", "epochs_to_90": "epochs to 90 %"}[key]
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
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def csv_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    """The same table as CSV text."""
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(header)
    for row in rows:
        writer.writerow(["" if v is None else (f"{v:.4f}" if isinstance(v, float) else v) for v in row])
    return buffer.getvalue()


SEED_HEADER = ("Encoder", "Loss", "PD", "Data", "Config", "n_seeds")


@dataclass
class SeedRow:
    """One configuration (minus seed): its runs and each metric's summary over seeds."""

    label: str
    runs: list[Run]
    stats: dict[str, SeedSummary]
    vs: dict[str, float] | None = None  # the paired L-mAP difference against the reference row

    def head(self) -> list[Any]:
        r = self.runs[0]
        return [r.get("encoder"), str(r.get("loss")).upper(), "yes" if r.get("pd") else "no",
                r.get("data"), self.label, len(self.runs)]


def _cluster(labels: list[str]) -> list[str]:
    # the columns before Config already say encoder, loss, PD and data
    shown = ("encoder.", "loss.name", "pd", "model.stem", "data.dataset")
    out = []
    for label in labels:
        parts = [p for p in label.split() if not p.lstrip("~").startswith(shown)]
        out.append(" ".join(parts) if parts else "-")
    return out


def seed_rows(
    runs: Sequence[Run], metrics: Sequence[str] | None = None, against: str | None = None,
    level: float = 0.95, n_boot: int = 1000, ignore: Sequence[str] = (),
) -> list[SeedRow]:
    """Runs grouped by configuration minus seed (:mod:`dotloc.reporting.seed_groups`), each
    metric's mean, std and t interval over seeds; with one seed, L-mAP's interval is a
    bootstrap over the run's recorded test images (``test_frames.npz``) instead.

    ``against`` (``'loss=pdl pd=true'``) names the reference row: every other row gets the
    paired bootstrap difference of its L-mAP to it, over test images pooled across seeds
    (:func:`dotloc.evaluation.bootstrap.paired_difference`); both rows need recorded frames.
    ``ignore``: config keys that must not split rows (:func:`~dotloc.reporting.seed_groups.group_runs`).
    """
    metrics = tuple(reported_keys() if metrics is None else metrics) + CURVE_KEYS
    groups = group_runs([r.config or dict(r.record) for r in runs], ignore)
    labels = _cluster([g.label for g in groups])
    rows = []
    for g, label in zip(groups, labels, strict=True):
        members = [runs[i] for i in g.members]
        stats = {}
        for m in metrics:
            values = [r.get(m) for r in members]
            stats[m] = summarise([float(v) for v in values if v is not None], level)
        lmap_key = next((m for m in metrics if m in ("lmap", TEST_LMAP)), None)
        if lmap_key and len(members) == 1 and (frames := members[0].frames()) is not None:
            ci = lmap_interval(frames, n_boot=n_boot, level=level, mode=_mode(members[0]))
            s = stats[lmap_key]
            stats[lmap_key] = SeedSummary(s.mean, s.std, ci.low, ci.high, s.n)
        rows.append(SeedRow(label, members, stats))
    if against:
        _compare(rows, groups, against, level, n_boot)
    return rows


def _mode(run: Run) -> str:
    return str(((run.config.get("evaluation") or {}).get("mode")) or "toolkit")


def _compare(rows: list[SeedRow], groups, against: str, level: float, n_boot: int) -> None:
    chosen = [row for row, g in zip(rows, groups, strict=True) if matches(g.config, against)]
    if len(chosen) != 1:
        found = "no row" if not chosen else f"{len(chosen)} rows ({'; '.join(r.label for r in chosen)})"
        raise ConfigError(
            f"--against {against!r} matches {found}; give key=value pairs of the config "
            f"(as in config.yaml, e.g. 'loss=pdl pd=true') that pick exactly one row."
        )
    ref = chosen[0]
    if any(r.frames() is None for r in ref.runs):
        raise ConfigError(f"--against: the reference row {ref.label!r} has runs without test_frames.npz; "
                          "rerun their tests (or eval.py) to record them.")
    for row in rows:
        if row is ref:
            continue
        mine, theirs = paired_seeds(row.runs, ref.runs)
        frames = [r.frames() for r in mine]
        if any(f is None for f in frames):
            row.vs = {"d_lmap": math.nan, "d_lmap_ci_low": math.nan, "d_lmap_ci_high": math.nan}
            continue
        d = paired_difference(frames, [r.frames() for r in theirs], level=level, n_boot=n_boot,
                              mode=_mode(row.runs[0]))
        row.vs = {"d_lmap": d.estimate, "d_lmap_ci_low": d.low, "d_lmap_ci_high": d.high,
                  "significant": bool(d.low > 0 or d.high < 0)}
        if len(mine) < len(row.runs) or len(theirs) < len(ref.runs):  # paired on the shared seeds only
            row.vs["seeds"] = ", ".join(str(_seed(r)) for r in mine)
    ref.vs = {"d_lmap": 0.0, "d_lmap_ci_low": 0.0, "d_lmap_ci_high": 0.0, "reference": True}


def _seed(run: Run) -> Any:
    return run.config.get("seed", run.record.get("seed"))


def paired_seeds(runs: Sequence[Run], reference: Sequence[Run]) -> tuple[list[Run], list[Run]]:
    """The runs of a row and of the reference row that share a seed, in seed order, so that a
    paired difference compares like with like (with unequal seed sets, averaging each side
    would count the seeds' own spread as a difference). Without a shared seed: all runs of
    both."""
    ref = {_seed(r): r for r in reference if _seed(r) is not None}
    mine = {_seed(r): r for r in runs if _seed(r) is not None}
    common = sorted(set(ref) & set(mine), key=str)
    if not common or len(mine) < len(runs) or len(ref) < len(reference):
        return list(runs), list(reference)
    return [mine[s] for s in common], [ref[s] for s in common]


def seed_tables(rows: Sequence[SeedRow], metrics: Sequence[str] | None = None) -> tuple[str, str]:
    """(markdown, CSV) of :func:`seed_rows`: ``58.0 ± 2.1 (n=3)`` cells in markdown; in CSV
    ``<metric>_mean``, ``_std``, ``_ci_low``, ``_ci_high`` per metric and ``n_seeds``."""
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
        cells = [_fmt(v) if not isinstance(v, str) else v for v in row.head()]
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


def _num(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{value:.4f}" if isinstance(value, float) else str(value)


def write_report(
    runs: Sequence[Run], out_dir: str | os.PathLike, against: str | None = None, n_boot: int = 1000,
    ignore: Sequence[str] = (), budgets: Sequence[int] = (),
) -> dict[str, Path]:
    """Write ``ablation.md`` / ``ablation.csv`` (runs grouped by configuration minus seed, with
    intervals: :func:`seed_rows`), ``table4.md`` (the paper's encoder x loss x PD layout, seeds
    averaged: :func:`ablation_table`) and ``lap_curves.png`` (mean L-AP per row with a band over
    seeds) for ``runs`` into ``out_dir``; with ``budgets`` (epoch counts) also ``epoch_budget.md``:
    whether a run of that many epochs would order the rows as the full runs do
    (:mod:`dotloc.reporting.epoch_budget`)."""
    if not runs:
        raise ConfigError("No runs to report on: check the directory or the filters.")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = seed_rows(runs, against=against, n_boot=n_boot, ignore=ignore)
    md, table_csv = seed_tables(rows)
    links = [f"- {r.label} ({r.get('data')}): {r.record['wandb_url']}" for r in runs if r.record.get("wandb_url")]
    if links:
        md += "\nW&B runs:\n" + "\n".join(links) + "\n"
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
