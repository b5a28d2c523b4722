"""The scores of a set of frames: one registry of named metrics, one function that computes them.

Every number an evaluation reports is a :class:`Metric` registered here: a key, a function of
the :class:`Scores` of a set of frames (L-AP, F1 counts and counting errors, computed once by
:func:`score`) and a few flags saying where it is shown. Both front ends go through
:func:`score` and :meth:`Scores.values`: :class:`~dotloc.evaluation.LocalizationMetrics`
(validation and test during training) and :func:`~dotloc.evaluation.results.score_frames`
(``src/eval.py``). The readers take their keys from :func:`registered`, :func:`summary_keys` and
:func:`reported_keys`, never from a list of their own:

- ``metrics.json`` (:func:`~dotloc.evaluation.metrics_file.metrics_document`): every metric
  with ``document=True``, beside the L-AP curve ``ap``;
- the console table of ``src/eval.py`` (:func:`~dotloc.eval.outputs.summary_rows`):
  every metric, under its label;
- ``run.json``'s per-test summary (:mod:`dotloc.training.records`): ``summary=True``;
- the ``runs.py report`` table (:func:`~dotloc.reporting.runs.ablation_table`): ``reported=True``
  (these are also the metrics that get per-seed statistics columns).

A new metric is one function and one registration, e.g. the people missed at the F1 radius::

    @metric("missed@{radius}", label="missed@{radius}", kind=int, summary=True)
    def _missed(s: Scores) -> float:
        return s.f1.fn

``{radius}`` in a key or label is the F1 radius in pixels (``f1@5`` at the default 5 px).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import partial
from statistics import fmean
from typing import Any

from dotloc.errors import ConfigError
from dotloc.evaluation.counting import CountErrors, frame_count_errors
from dotloc.evaluation.f1 import MatchCounts, frame_match_counts
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import DEFAULT_THRESHOLDS, LapResult, evaluate_lap

#: The radius (px) of precision, recall and F1 (``f1@5``).
F1_RADIUS = 5.0
#: AP reported beside L-mAP (``ap@5`` ... ``ap@20``), evaluated even when not among the thresholds.
REPORTED_THRESHOLDS = (5, 10, 15, 20)
#: AP columns of the per-sequence and per-group tables and of the run listing (the paper's).
SEQUENCE_THRESHOLDS = (10, 15, 20)
#: Keys of ``metrics.json`` that are not metrics: the L-AP mode and curve.
RESERVED = ("mode", "ap")


@dataclass(frozen=True)
class Scores:
    """What the metrics of a set of frames are computed from (original frame pixels).

    ``lap`` holds AP at ``thresholds`` and at :data:`REPORTED_THRESHOLDS`; ``lmap`` is the mean
    over ``thresholds`` only. ``f1`` are the match counts at ``f1_radius`` px.
    """

    frames: list[Frame]
    mode: str
    thresholds: tuple[int | float, ...]
    lap: LapResult
    f1: MatchCounts
    counts: CountErrors
    f1_radius: float = F1_RADIUS

    @property
    def lmap(self) -> float:
        """L-mAP (percent): the mean AP over ``thresholds``."""
        return fmean(self.lap.ap_at(t) for t in self.thresholds)

    @property
    def ap(self) -> dict[int | float, float]:
        """AP (percent) at each of ``thresholds``: the L-AP curve."""
        return {t: float(self.lap.ap_at(t)) for t in self.thresholds}

    @property
    def n_images(self) -> int:
        """Images scored."""
        return len(self.frames)

    @property
    def n_gt(self) -> int:
        """Ground-truth points of all images scored."""
        return self.lap.n_gt_total

    @property
    def n_pred(self) -> int:
        """Predictions of all images scored."""
        return self.lap.n_pred_total

    def values(self, per_threshold: bool = True) -> dict[str, Any]:
        """Every registered metric as a Python float, keyed by name (F1 keys after
        ``f1_radius``), and with ``per_threshold`` the L-AP curve under ``ap``."""
        out = {m.name(self.f1_radius): float(m.fn(self)) for m in registered()}
        if per_threshold:
            out["ap"] = self.ap
        return out


@dataclass(frozen=True)
class Metric:
    """One named metric: ``fn(scores) -> number`` and where it is shown.

    ``key`` and ``label`` may hold ``{radius}`` (the F1 radius). ``kind`` is its type in
    ``metrics.json`` (``float`` or ``int``); the console shows it with ``digits`` decimals, in
    percent when ``percent`` (a rate in [0, 1] shown times 100), under its label with ``unit``
    (``L-mAP (%)``, ``F1@5 (0-1)``): the console shows the number that ``metrics.json`` holds. ``document``: a top-level key of
    ``metrics.json`` (AP at a threshold lives in the ``ap`` curve instead); ``summary``: in
    ``run.json``'s test summary; ``reported``: a column of ``runs.py report`` and of the
    per-seed statistics (implies ``summary``).
    """

    key: str
    fn: Callable[[Scores], float]
    label: str
    kind: type = float
    percent: bool = False
    digits: int = 2
    unit: str = ""
    document: bool = True
    summary: bool = False
    reported: bool = False

    def name(self, radius: float = F1_RADIUS) -> str:
        """The key with the F1 radius filled in (``f1@5``)."""
        return self.key.format(radius=f"{radius:g}")

    def title(self, radius: float = F1_RADIUS) -> str:
        """The label with the F1 radius filled in (``F1@5``)."""
        return self.label.format(radius=f"{radius:g}")

    def heading(self, radius: float = F1_RADIUS, detail: str = "") -> str:
        """The label with its unit and ``detail`` in brackets (``L-mAP (%, τ 1..25 px)``,
        ``F1@5 (0-1)``), as the console table shows it."""
        inside = ", ".join(part for part in (self.unit, detail) if part)
        return f"{self.title(radius)} ({inside})" if inside else self.title(radius)


_REGISTRY: dict[str, Metric] = {}


def register(entry: Metric) -> Metric:
    """Add ``entry`` to the registry (shown after those registered before it).

    Raises:
        ConfigError: its key is taken (by another metric or by ``mode`` / ``ap``).
    """
    if entry.key in _REGISTRY or entry.name() in RESERVED:
        raise ConfigError(
            f"A metric named {entry.key!r} is already registered (or the name is reserved: "
            f"{RESERVED}); choose another key, or unregister({entry.key!r}) first."
        )
    _REGISTRY[entry.key] = entry
    return entry


def metric(key: str, **flags: Any) -> Callable[[Callable[[Scores], float]], Callable[[Scores], float]]:
    """Decorator: register the function as the metric ``key`` (``flags``: see :class:`Metric`,
    ``label`` defaults to ``key``)."""

    def add(fn: Callable[[Scores], float]) -> Callable[[Scores], float]:
        register(Metric(key, fn, **{"label": key, **flags}))
        return fn

    return add


def unregister(key: str) -> None:
    """Remove the metric ``key`` (a no-op when it is not registered)."""
    _REGISTRY.pop(key, None)


def registered() -> tuple[Metric, ...]:
    """The registered metrics, in the order they are shown."""
    return tuple(_REGISTRY.values())


def summary_keys(radius: float = F1_RADIUS) -> tuple[str, ...]:
    """Names of the metrics in ``run.json``'s test summary (``summary`` or ``reported``)."""
    return tuple(m.name(radius) for m in registered() if m.summary or m.reported)


def reported_keys(radius: float = F1_RADIUS) -> tuple[str, ...]:
    """Names of the metrics of the ``runs.py report`` table and the per-seed statistics."""
    return tuple(m.name(radius) for m in registered() if m.reported)


def lookup(name: str, radius: float = F1_RADIUS) -> Metric | None:
    """The metric registered under ``name`` (``f1@5``), or None."""
    return next((m for m in registered() if m.name(radius) == name), None)


def _number(t: Any) -> int | float:
    try:
        value = float(t)
    except (TypeError, ValueError):
        raise ConfigError(f"Thresholds must be numbers (pixels); got {t!r}.") from None
    return int(value) if value.is_integer() else value


def score(
    frames: Iterable[Frame],
    thresholds: Sequence[float] | None = None,
    mode: str = "toolkit",
    f1_radius: float = F1_RADIUS,
    per_sequence: bool = False,
) -> Scores:
    """The :class:`Scores` of ``frames``: L-AP at ``thresholds`` (pixels, default 1..25) and at
    :data:`REPORTED_THRESHOLDS` in ``mode``, match counts at ``f1_radius`` px and counting
    errors. ``per_sequence=True`` also computes the L-AP of each sequence (``lap.sequences``).
    An empty set scores L-mAP 0 and NaN counting errors."""
    frames = list(frames)
    chosen = DEFAULT_THRESHOLDS if thresholds is None else thresholds
    chosen = tuple(dict.fromkeys(_number(t) for t in chosen))
    wanted = tuple(dict.fromkeys([*chosen, *REPORTED_THRESHOLDS]))
    lap = evaluate_lap(frames, thresholds=wanted, mode=mode, per_sequence=per_sequence)
    return Scores(
        frames=frames,
        mode=mode,
        thresholds=chosen,
        lap=lap,
        f1=frame_match_counts(frames, f1_radius),
        counts=frame_count_errors(frames),
        f1_radius=float(f1_radius),
    )


# -- the metrics --------------------------------------------------------------------------------
@metric("lmap", label="L-mAP", unit="%", summary=True, reported=True)
def _lmap(s: Scores) -> float:
    return s.lmap


def _ap_at(threshold: float, s: Scores) -> float:
    return s.lap.ap_at(threshold)


for _t in REPORTED_THRESHOLDS:  # in metrics.json through the curve ``ap``; @5 and @10 reported
    metric(f"ap@{_t}", label=f"L-AP@{_t}", unit="%", document=False, summary=True, reported=_t in (5, 10))(
        partial(_ap_at, _t)
    )
del _t


# F1, precision and recall are fractions (0-1) in metrics.json, reports and the console alike
@metric("f1@{radius}", label="F1@{radius}", digits=3, unit="0-1", summary=True, reported=True)
def _f1(s: Scores) -> float:
    return s.f1.f1


@metric("precision@{radius}", label="precision@{radius}", digits=3, unit="0-1")
def _precision(s: Scores) -> float:
    return s.f1.precision


@metric("recall@{radius}", label="recall@{radius}", digits=3, unit="0-1")
def _recall(s: Scores) -> float:
    return s.f1.recall


@metric("mae", label="MAE", summary=True, reported=True)
def _mae(s: Scores) -> float:
    return s.counts.mae


@metric("rmse", label="RMSE")
def _rmse(s: Scores) -> float:
    return s.counts.rmse


@metric("nmae", label="nMAE (per image, /(gt+1))", digits=4)  # not Tr-nMAE (per flight, /gt)
def _nmae(s: Scores) -> float:
    return s.counts.nmae


@metric("n_images", label="images", kind=int)
def _n_images(s: Scores) -> float:
    return s.n_images


@metric("n_gt", label="GT points", kind=int)
def _n_gt(s: Scores) -> float:
    return s.n_gt


@metric("n_pred", label="predictions", kind=int)
def _n_pred(s: Scores) -> float:
    return s.n_pred
