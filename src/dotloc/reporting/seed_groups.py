"""Runs grouped by configuration minus seed, and each group's mean, std and t interval.

Two runs belong to one group when their resolved configs (``config.yaml``) agree on every key
that can change the result: everything except the seed and the bookkeeping in :data:`IGNORED`
(paths, loggers, names, tags, worker counts, the progress bar). A group's label is the set of
keys whose values differ between the groups, so a table says ``scheduler.name=warmup_cosine``
rather than repeating the whole config.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from dotloc.errors import ConfigError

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
