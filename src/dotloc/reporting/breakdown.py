"""L-AP broken down by sequence, by altitude band and by crowd size, from evaluated frames.

The frames are :class:`~dotloc.evaluation.Frame` records with ground truth and predictions in
original pixels, e.g. ``evaluate_checkpoint(ckpt, data, "test").frames``. Each group's L-AP is
computed by :func:`~dotloc.evaluation.evaluate_lap` on the group's frames alone (pooled over
them, as the whole split is pooled), so a group is scored like a small test set of its own.

- ``by="sequence"``: one group per sequence;
- ``by="altitude"``: bands of the flight altitude, parsed from UP-COUNT / synthetic image names
  ``<seq>__<frame>__<altitude>``; DroneCrowd names carry no altitude, so its frames all fall in
  the ``unknown`` group;
- ``by="count"``: bands of the number of ground-truth people in the frame;
- or any function ``frame -> label``.

A group whose evaluated frames hold no ground truth has no L-AP (``lmap`` is None): in toolkit
mode frames without people are not evaluated, so the ``0`` crowd-size band never has one, and
a sequence without any detection is skipped (as the toolkit skips it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.frames import Frame, sort_key
from dotloc.evaluation.lap import DEFAULT_THRESHOLDS, evaluate_lap
from dotloc.evaluation.scores import SEQUENCE_THRESHOLDS

ALTITUDE_EDGES: tuple[float, ...] = (40.0, 60.0, 80.0)
COUNT_EDGES: tuple[int, ...] = (1, 20, 50, 100)
#: AP columns of a group's row: those of the per-sequence table.
GROUP_THRESHOLDS: tuple[int, ...] = SEQUENCE_THRESHOLDS
UNKNOWN = "unknown"
GROUPINGS = ("sequence", "altitude", "count")


@dataclass(frozen=True)
class Bands:
    """Half-open bands ``[e_i, e_(i+1))`` around sorted ``edges``, with readable labels.

    ``integer=True`` labels whole-number bands by their members (``0``, ``1-19``, ``100+``);
    otherwise ``< 40 m``, ``40-60 m``, ``>= 80 m`` with ``unit``.
    """

    edges: tuple[float, ...]
    unit: str = ""
    integer: bool = False

    def __post_init__(self) -> None:
        edges = tuple(float(e) for e in self.edges)
        if not edges or any(b <= a for a, b in pairwise(edges)):
            raise ConfigError(f"Band edges must be increasing numbers; got {list(self.edges)}.")
        if self.integer and not all(e.is_integer() and e >= 1 for e in edges):
            raise ConfigError(
                f"Count band edges must be whole numbers >= 1; got {list(self.edges)}."
            )
        object.__setattr__(self, "edges", edges)

    @property
    def labels(self) -> list[str]:
        """The band labels, lowest band first."""
        e = self.edges
        if self.integer:
            ints = [int(v) for v in e]
            lows = [0, *ints]
            out = [f"{lo}" if hi - lo == 1 else f"{lo}-{hi - 1}" for lo, hi in zip(lows, ints)]
            return [*out, f"{ints[-1]}+"]
        u = self.unit
        inner = [f"{_num(a)}-{_num(b)}{u}" for a, b in pairwise(e)]
        return [f"< {_num(e[0])}{u}", *inner, f">= {_num(e[-1])}{u}"]

    def label(self, value: float) -> str:
        """The label of the band holding ``value``; ``unknown`` for NaN."""
        if value is None or not math.isfinite(float(value)):
            return UNKNOWN
        return self.labels[int(np.searchsorted(self.edges, float(value), side="right"))]


def _num(value: float) -> str:
    return f"{value:g}"


def frame_altitude(frame: Frame) -> float:
    """The altitude (metres) in the frame's name ``<seq>__<frame>__<altitude>``; NaN if none."""
    parts = (frame.name or "").split("__")
    if len(parts) != 3:
        return math.nan
    try:
        value = float(parts[2])
    except ValueError:
        return math.nan
    return value if math.isfinite(value) else math.nan


@dataclass(frozen=True)
class GroupLap:
    """The L-AP of one group: frames given and evaluated, points, L-mAP and AP per threshold.

    ``lmap`` and ``ap`` are None / empty when no ground truth entered the evaluation.
    """

    group: str
    n_frames: int
    n_evaluated: int
    n_gt: int
    n_pred: int
    lmap: float | None
    ap: dict[float, float] = field(default_factory=dict)


def _grouping(
    by: str | Callable[[Frame], Any],
    altitude_edges: Sequence[float],
    count_edges: Sequence[int],
) -> tuple[Callable[[Frame], str], list[str] | None]:
    """(frame -> label, the labels in display order or None for natural order)."""
    if callable(by):
        return (lambda f: str(by(f))), None
    if by == "sequence":
        return (lambda f: f.sequence), None
    if by == "altitude":
        bands = Bands(tuple(altitude_edges), unit=" m")
        return (lambda f: bands.label(frame_altitude(f))), [*bands.labels, UNKNOWN]
    if by == "count":
        bands = Bands(tuple(count_edges), integer=True)
        return (lambda f: bands.label(len(f.gt))), bands.labels
    raise ConfigError(f"Unknown breakdown {by!r}; choose one of {GROUPINGS} or pass a function.")


def lap_by_group(
    frames: Iterable[Frame],
    by: str | Callable[[Frame], Any] = "sequence",
    *,
    thresholds: Sequence[float] | None = None,
    mode: str = "toolkit",
    altitude_edges: Sequence[float] = ALTITUDE_EDGES,
    count_edges: Sequence[int] = COUNT_EDGES,
    report: Sequence[float] = GROUP_THRESHOLDS,
) -> list[GroupLap]:
    """L-AP of each group of ``frames`` (see the module docs), groups in display order.

    ``thresholds`` (pixels, default 1..25) are averaged into ``lmap``; ``ap`` also holds the
    ``report`` thresholds, evaluated even when not among them. Bands without frames are left out.
    """
    frames = list(frames)
    key, order = _grouping(by, altitude_edges, count_edges)
    groups: dict[Any, list[Frame]] = {}
    for f in frames:
        groups.setdefault(key(f), []).append(f)
    if order is None:
        labels = sorted(groups, key=sort_key)
    else:
        labels = [label for label in order if label in groups]
    taus = tuple(thresholds if thresholds is not None else DEFAULT_THRESHOLDS)
    evaluated = tuple(sorted({float(t) for t in taus} | {float(t) for t in report}))
    out = []
    for label in labels:
        result = evaluate_lap(groups[label], thresholds=evaluated, mode=mode)
        scored = result.n_gt > 0
        out.append(
            GroupLap(
                group=str(label),
                n_frames=len(groups[label]),
                n_evaluated=result.n_frames,
                n_gt=result.n_gt_total,
                n_pred=result.n_pred_total,
                lmap=float(np.mean([result.ap_at(t) for t in taus])) if scored else None,
                ap={float(t): result.ap_at(t) for t in evaluated} if scored else {},
            )
        )
    return out


def breakdown_table(
    groups: Sequence[GroupLap], name: str = "group", report: Sequence[float] = GROUP_THRESHOLDS
) -> tuple[list[str], list[list[Any]]]:
    """``(header, rows)`` of :func:`lap_by_group`'s result, for
    :func:`~dotloc.reporting.runs.markdown_table` or a DataFrame."""
    header = [name, "frames", "GT", "pred", "L-mAP", *(f"L-AP@{_num(float(t))}" for t in report)]
    rows = []
    for g in groups:
        ap = [g.ap.get(float(t)) if g.lmap is not None else None for t in report]
        rows.append([g.group, g.n_frames, g.n_gt, g.n_pred, g.lmap, *ap])
    return header, rows
