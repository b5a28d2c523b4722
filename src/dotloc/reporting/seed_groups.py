"""Runs grouped by configuration minus seed, and each group's mean, std and t interval.

Two runs belong to one group when their resolved configs (``config.yaml``) agree on every key
that can change the result: everything except the seed and the bookkeeping in :data:`IGNORED`
(paths, loggers, names, tags, worker counts, the progress bar). A group's label is the set of
keys whose values differ between the groups, so a table says ``scheduler.name=warmup_cosine``
rather than repeating the whole config.

:func:`seed_rows` turns runs (:class:`~dotloc.reporting.run_records.Run`) into such groups with
each metric's summary over seeds, and with ``against`` a paired bootstrap difference of each
row's L-mAP to a reference row (:func:`paired_seeds` pairs the seeds the two rows share).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from dotloc.errors import ConfigError
from dotloc.evaluation.bootstrap import lmap_interval, paired_difference
from dotloc.evaluation.scores import reported_keys
from dotloc.reporting.run_records import TEST_LMAP, Run
from dotloc.reporting.stability import CURVE_KEYS

#: Config keys (dotted; a trailing "." means the whole subtree) that never split a group.
IGNORED: tuple[str, ...] = (
    "seed",
    "paths.",
    "hydra.",
    "logger.",
    "logger",
    "experiment_name",
    "tags",
    "resume",
    "data.num_workers",
    "data.root",  # where this machine keeps the data set, not which one (data.dataset, data.synthetic)
    "callbacks.model_checkpoint.",  # how checkpoints are written; the choice is monitor.*
    "callbacks.progress_bar.",
    "callbacks.progress_bar",
    "callbacks.prediction_samples.",
    "callbacks.lap_plot.",
    "callbacks.epoch_lines",  # console lines
    # the encoder group's values, repeated inside the model node; the readout follows the loss
    "model._target_",
    "model.encoder",
    "model.encoder_weights",
    "model.readout",
    # how the network and the loader run, not what they compute
    "model.channels_last",
    "model.compile",
    "data.pin_memory",
    "data.prefetch_factor",
    "data.cache",
    "data.cache_dir",
)


def flatten(cfg: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Dotted keys of a nested mapping; lists stay values (``data.train_crop: [512, 256]``)."""
    out: dict[str, Any] = {}
    for key, value in cfg.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


#: Last parts of keys that name where a run writes (they differ between any two runs).
IGNORED_LEAVES: tuple[str, ...] = ("dirpath", "default_root_dir", "run_dir", "save_dir", "output_dir", "log_dir")


def _ignored(key: str, extra: Sequence[str] = ()) -> bool:
    if key.rsplit(".", 1)[-1] in IGNORED_LEAVES:
        return True
    return any(key == i or key.startswith(i.rstrip(".") + ".") for i in (*IGNORED, *extra))


def _text(value: Any) -> str:
    """A value as written on a command line: true/false/null, lists as [a,b]."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_text(v) for v in value) + "]"
    if isinstance(value, float) and value.is_integer():
        return repr(value)
    return str(value)


@dataclass
class Group:
    """Runs sharing a configuration minus seed: their indices and the config they share."""

    config: dict[str, Any]
    members: list[int] = field(default_factory=list)
    label: str = ""


def group_runs(configs: Sequence[Mapping[str, Any]], ignore: Sequence[str] = ()) -> list[Group]:
    """Group run configs (nested, as in ``config.yaml``) by everything but seed and bookkeeping
    (:data:`IGNORED`, and keys ending in :data:`IGNORED_LEAVES`).

    Groups keep the order of their first run. Each label lists ``key=value`` for the keys that
    differ between groups (``~key``: unset in this group; the options of a group picked by
    ``<node>.name`` are left to the name), ``"all runs"`` when there is one group. ``ignore``
    adds keys (or subtrees) that must not split groups, e.g. an option older runs lack."""
    groups: dict[tuple, Group] = {}
    for i, cfg in enumerate(configs):
        flat = {k: v for k, v in flatten(cfg).items() if not _ignored(k, ignore)}
        key = tuple(sorted((k, _text(v)) for k, v in flat.items()))
        groups.setdefault(key, Group(config=flat)).members.append(i)
    out = list(groups.values())
    keys = sorted({k for g in out for k in g.config})
    varying = [k for k in keys if len({_text(g.config.get(k, "<unset>")) for g in out}) > 1]
    # a node chosen by name (loss.name=mse) or class (callbacks.ema._target_) brings its own
    # options: label it by that key only, shown as node=value, or ~node where a group lacks it
    keyed = {k.rsplit(".", 1)[0]: k for k in varying if k.endswith((".name", "._target_"))}
    varying = [k for k in varying if k in keyed.values() or k.rsplit(".", 1)[0] not in keyed]
    for g in out:
        parts = []
        for k in varying:
            node = k.rsplit(".", 1)[0] if k in keyed.values() else k
            if k not in g.config:
                parts.append(f"~{node}")
            elif k.endswith("._target_"):
                parts.append(f"{node}={str(g.config[k]).rsplit('.', 1)[-1]}")
            else:
                parts.append(f"{k}={_text(g.config[k])}")
        g.label = " ".join(parts) if parts else "all runs"
    return out


def matches(config: Mapping[str, Any], selector: str) -> bool:
    """Whether a (flat or nested) config has every ``key=value`` of ``selector``
    (space-separated, as on the command line: ``'loss=pdl pd=true'``)."""
    flat = flatten(config) if any(isinstance(v, Mapping) for v in config.values()) else dict(config)
    pairs = selector.split()
    if not pairs:
        raise ConfigError("The reference row selector is empty; give key=value pairs, e.g. 'loss=pdl pd=true'.")
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ConfigError(f"Reference row selector {selector!r}: {pair!r} is not key=value.")
        if key not in flat and f"{key}.name" in flat:  # loss=pdl means loss.name=pdl
            key = f"{key}.name"
        if key not in flat or _text(flat[key]).lower() != value.strip("'\"").lower():
            return False
    return True


@dataclass(frozen=True)
class SeedSummary:
    """Mean, sample std and a t interval of one metric over a group's seeds."""

    mean: float
    std: float
    ci_low: float
    ci_high: float
    n: int

    def text(self, digits: int = 1) -> str:
        """``58.0 ± 2.1 (n=3)``: mean ± half the interval's width; ``(n=1)`` without a spread."""
        if self.n < 1:
            return "-"
        if not math.isfinite(self.ci_high - self.ci_low):
            return f"{self.mean:.{digits}f} (n={self.n})"
        half = (self.ci_high - self.ci_low) / 2
        return f"{self.mean:.{digits}f} ± {half:.{digits}f} (n={self.n})"


def summarise(values: Sequence[float], level: float = 0.95) -> SeedSummary:
    """Mean, std (ddof 1) and the Student t interval of the mean at ``level``.

    With one value the std and the interval are NaN: one seed says nothing about seed spread
    (the report then gives a bootstrap over test images where predictions are recorded)."""
    if not 0.0 < level < 1.0:
        raise ConfigError(f"The interval level must be in (0, 1), e.g. 0.95; got {level!r}.")
    x = np.asarray([v for v in values if v is not None and math.isfinite(float(v))], dtype=np.float64)
    n = len(x)
    if n == 0:
        return SeedSummary(math.nan, math.nan, math.nan, math.nan, 0)
    mean = float(x.mean())
    if n == 1:
        return SeedSummary(mean, math.nan, math.nan, math.nan, 1)
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + level / 2, df=n - 1)) * std / math.sqrt(n)
    return SeedSummary(mean, std, mean - half, mean + half, n)


@dataclass
class SeedRow:
    """One configuration (minus seed): its runs and each metric's summary over seeds."""

    label: str
    runs: list[Run]
    stats: dict[str, SeedSummary]
    vs: dict[str, float] | None = None  # the paired L-mAP difference against the reference row

    def head(self) -> list[Any]:
        """Encoder, loss, PD, data, the row's config label and its number of seeds."""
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
    """Runs grouped by configuration minus seed (:func:`group_runs`), each metric's mean, std
    and t interval over seeds; with one seed, L-mAP's interval is a bootstrap over the run's
    recorded test images (``test_frames.npz``) instead.

    ``against`` (``'loss=pdl pd=true'``) names the reference row: every other row gets the
    paired bootstrap difference of its L-mAP to it, over test images pooled across seeds
    (:func:`dotloc.evaluation.bootstrap.paired_difference`); both rows need recorded frames.
    ``ignore``: config keys that must not split rows (:func:`group_runs`).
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


def _compare(rows: list[SeedRow], groups: Sequence[Group], against: str, level: float, n_boot: int) -> None:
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
