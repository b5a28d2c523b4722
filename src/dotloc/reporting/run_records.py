"""Local run records for the run browser: find them, filter them, sort them.

A run is a directory holding ``run.json`` (see :mod:`dotloc.training.records`), possibly with
``metrics.json`` (final test metrics) and ``epochs.jsonl``. Everything here works offline; runs
that were synced to W&B carry their link. Files are read through :mod:`dotloc.run_files`, the
reader training uses too.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames_file import frames_file_name, read_frames
from dotloc.evaluation.metrics_file import METRICS_FILE
from dotloc.evaluation.scores import lookup
from dotloc.reporting.stability import CURVE_KEYS, curve_stats, read_epochs
from dotloc.run_files import RUN_FILE, metrics_problems, read_json_object

#: The listing's name of the test L-mAP (``lmap`` in metrics.json).
TEST_LMAP = "test_lmap"
#: The listing's name of the held-out test's L-mAP (``test_held_out.lmap`` in metrics.json).
HELD_OUT_LMAP = "held_out_lmap"
#: The second test stage: the synthetic set's held-out styles, tested beside the first.
HELD_OUT = "test_held_out"


class NoRunsError(DataError):
    """The folder the run browser was pointed at does not exist (no run has been made yet)."""


@dataclass
class Run:
    """One training run's record."""

    path: Path
    record: dict[str, Any]
    metrics: dict[str, Any] = field(default_factory=dict)
    #: the test stage the metrics and frames are of: ``test``, or ``test_held_out`` (the
    #: synthetic set's held-out styles, tested beside the first)
    stage: str = "test"
    #: what is wrong with the values of metrics.json (:func:`dotloc.run_files.metrics_problems`)
    problems: list[str] = field(default_factory=list)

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
        return Run(self.path, record, dict(held or {}), stage, list(self.problems))

    def check(self) -> None:
        """A DataError naming metrics.json and each wrong-typed value, if it has any."""
        if self.problems:
            raise DataError(
                f"{self.path / METRICS_FILE}: {'; '.join(self.problems)}. Fix the file (or rerun "
                f"the run's test with src/eval.py), or leave this run out with a filter."
            )

    def get(self, key: str) -> Any:
        """A column value: ``path``, a metric of the test (``test_lmap`` or any registered
        metric, ``ap@T`` from the AP curve: from metrics.json, else the record's test
        summary), ``held_out_lmap``, else a record field, else a metrics.json entry."""
        if key == "path":
            return str(self.path)
        if key in CURVE_KEYS:  # from epochs.jsonl (dotloc.reporting.stability)
            path = self.path / "epochs.jsonl"
            if not path.is_file():
                return None
            value = curve_stats(read_epochs(path), self.record.get("monitor") or "val/lmap")[key]
            return None if value is None or math.isnan(value) else value
        if key == HELD_OUT_LMAP:
            held = self.metrics.get(HELD_OUT)
            summary = self.record.get(HELD_OUT)
            for source in (held, summary):
                if isinstance(source, dict) and source.get("lmap") is not None:
                    return source["lmap"]
            return None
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
        folder = self.path / "checkpoints"
        found = sorted(folder.glob("best-*.ckpt")) or sorted(folder.glob("last*.ckpt"))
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
        """``encoder LOSS PD`` (or the stem in place of PD)."""
        pd = "PD" if self.record.get("pd") else self.record.get("stem", "?")
        return f"{self.record.get('encoder', '?')} {str(self.record.get('loss', '?')).upper()} {pd}"


class RunRecordWarning(UserWarning):
    """A run record or metrics file that could not be read (the run browser goes on without it)."""


def _warn(message: str) -> None:
    warnings.warn(message, RunRecordWarning, stacklevel=3)


def _read(path: Path) -> tuple[dict[str, Any], str | None]:
    try:
        return read_json_object(path)
    except OSError as err:
        return {}, f"cannot be read ({err.strerror or err})"


def find_runs(root: str | os.PathLike, warn: Callable[[str], None] | None = None) -> list[Run]:
    """All runs below ``root`` (a log directory, a multirun directory or one run directory).

    A ``run.json`` that cannot be read (not JSON, not an object, unreadable) is skipped, and a
    ``metrics.json`` that cannot be read is left out of its run, each with a message naming the
    file passed to ``warn`` (default: :func:`warnings.warn`); the other runs are listed. A
    ``metrics.json`` with wrong-typed values is kept, its problems in :attr:`Run.problems`
    (a report refuses the run, naming them: :meth:`Run.check`).

    Raises:
        NoRunsError: ``root`` does not exist.
    """
    root = Path(root).expanduser()
    if not root.exists():
        raise NoRunsError(f"No such directory: {root}. Runs are recorded under logs/ (paths.log_dir).")
    if warn is None:
        warn = _warn
    runs = []
    for record_path in sorted(root.rglob(RUN_FILE)):
        record, problem = _read(record_path)
        if problem:
            warn(f"{record_path} {problem}; skipped that run (fix or remove the file).")
            continue
        metrics_path = record_path.with_name(METRICS_FILE)
        metrics: dict[str, Any] = {}
        problems: list[str] = []
        if metrics_path.is_file():
            metrics, problem = _read(metrics_path)
            if problem:
                warn(f"{metrics_path} {problem}; listed the run without its test metrics.")
            problems = metrics_problems(metrics)
        runs.append(Run(record_path.parent, record, metrics, problems=problems))
    return runs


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
