"""Localisation average precision (L-AP at a distance threshold, L-mAP over thresholds).

Two modes:

``mode="toolkit"`` (default) gives the numbers of the public DroneCrowd-VID toolkit (Python
port), so results compare with published tables. Its protocol, quirks included:

1. every detection becomes a 20 x 20 box ``(x - 10, y - 10)`` clamped at 0 before its centre
   is taken, so a point closer than 10 px to the left / top border moves to 10 px; negative
   confidences are clamped to 0 the same way;
2. only frames holding at least one GT point are evaluated (detections on empty frames are
   never counted); a sequence with no detection on any frame between its first and last frame
   with GT is skipped, and its GT points do not count;
3. per frame, detections are taken highest confidence first, each matched to the nearest GT
   point not yet taken within the threshold; equally near GT points go to the later one;
4. all detections are pooled, ranked by confidence; precision ``TP / max(1, TP + FP)``,
   recall ``TP / max(1, n_gt)``; AP is the VOC all-point interpolated area, times 100.

Sort order. The port sorts with numpy's default (unstable) sort: per frame an ascending sort
reversed, pooled a sort of the negated confidences. Its order among equal confidences is
therefore machine-dependent (numpy's SIMD sorts on AVX-512 machines reorder ties even in
short arrays). Here the stable equivalent is used: within a frame, among equal confidences
the later row of the prediction file comes first (what the reversed ascending sort gives
when stable); pooled, equal confidences keep their pooled order (sequences by id, frames by
id, then per-frame order). With distinct confidences (the usual case, and the reference case)
this is exactly the port.

``mode="strict"`` fixes the quirks: every frame is evaluated (detections on frames without
people are false positives), no border clamp and no confidence clamp, sequences without
detections still count their GT, equally near GT points go to the earlier one, ties within a
frame keep the file order, and pooled detections of equal confidence form one operating
point of the precision-recall curve (so AP does not depend on how ties are ordered).

Relative thresholds (``relative=True``) are fractions of each frame's shorter side. The
toolkit prints them as "0.5-3.0 %" but computes ``arange(0.005 * min(w, h), 0.031 * max(w, h),
0.005 * min(w, h))``, which for 16:9 frames is 0.5 %, 1.0 %, ..., 5.5 % (11 values); that is
the toolkit-mode default. Strict mode defaults to 11 values from 0.5 % to 3.0 % (0.25 % steps).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from statistics import fmean
from typing import Literal

import numpy as np

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame, Key, check_unique, sort_key
from dotloc.evaluation.sequential_matching import sequential_greedy_match

Mode = Literal["toolkit", "strict"]
MODES = ("toolkit", "strict")
DEFAULT_THRESHOLDS: tuple[int, ...] = tuple(range(1, 26))
STRICT_RELATIVE_FRACTIONS: tuple[float, ...] = tuple(
    round(0.005 + 0.0025 * k, 6) for k in range(11)
)
TOOLKIT_HALF_BOX = 10.0


def toolkit_relative_fractions(image_size: tuple[int, int] = (3840, 2160)) -> tuple[float, ...]:
    """The fractions of the shorter side the toolkit evaluates for frames of ``image_size`` (w, h).

    The toolkit's range stops at 3.1 % of the *longer* side: 11 values (0.5 % .. 5.5 %) for
    16:9 frames, 6 (0.5 % .. 3.0 %) for square ones.
    """
    short, long_ = min(image_size), max(image_size)
    count = len(np.arange(short * 0.005, long_ * 0.031, short * 0.005))
    return tuple(round(0.005 * (k + 1), 6) for k in range(count))


def voc_ap(recall: np.ndarray, precision: np.ndarray) -> float:
    """VOC all-point interpolated AP (0..1): precision made non-increasing from the right,
    summed over recall steps; ``recall`` / ``precision`` are in ranking order."""
    mrec = np.concatenate(([0.0], np.asarray(recall, dtype=np.float64), [1.0]))
    mpre = np.concatenate(([0.0], np.asarray(precision, dtype=np.float64), [0.0]))
    mpre[1:] = np.maximum.accumulate(mpre[::-1])[::-1][1:]
    steps = np.flatnonzero(mrec[1:] != mrec[:-1]) + 1
    return math.fsum(((mrec[steps] - mrec[steps - 1]) * mpre[steps]).tolist())


def ap_from_ranked(tp_ranked: np.ndarray, n_gt: int, block_ends: np.ndarray | None = None) -> float:
    """AP in percent from TP flags of detections ranked by confidence (highest first).

    ``block_ends`` (indices into the ranking) restricts the curve to those operating points,
    e.g. the last detection of each run of equal confidences.
    """
    tp = np.cumsum(tp_ranked, dtype=np.int64)
    fp = np.arange(1, len(tp_ranked) + 1, dtype=np.int64) - tp
    if block_ends is not None:
        tp, fp = tp[block_ends], fp[block_ends]
    precision = tp / np.maximum(1, tp + fp)
    recall = tp / max(1, n_gt)
    return voc_ap(recall, precision) * 100.0


@dataclass(frozen=True)
class SequenceSummary:
    """What one sequence contributed: evaluated frames, GT points and detections."""

    sequence: Key
    n_frames: int
    n_gt: int
    n_pred: int
    evaluated: bool
    ap: dict[float, float] | None = None
    lmap: float | None = None


@dataclass(frozen=True)
class LapResult:
    """L-AP (percent) per threshold and their mean, with what was evaluated.

    ``n_frames`` / ``n_gt`` / ``n_pred`` count what entered the evaluation (after the toolkit's
    skips); the ``*_total`` fields count everything given.
    """

    mode: str
    relative: bool
    thresholds: tuple[float, ...]
    ap: dict[float, float]
    lmap: float
    n_frames: int
    n_gt: int
    n_pred: int
    n_frames_total: int
    n_gt_total: int
    n_pred_total: int
    skipped_sequences: tuple[Key, ...] = ()
    sequences: dict[Key, SequenceSummary] = field(default_factory=dict)

    def ap_at(self, threshold: float) -> float:
        """AP (percent) at one of the evaluated thresholds."""
        for t, value in self.ap.items():
            if abs(float(t) - float(threshold)) <= 1e-9:
                return value
        raise ConfigError(f"Threshold {threshold} was not evaluated; evaluated: {list(self.ap)}.")

    def as_dict(self) -> dict[str, object]:
        """A JSON-friendly summary (per-threshold AP keyed by the threshold as a string)."""
        return {
            "mode": self.mode,
            "relative": self.relative,
            "lmap": self.lmap,
            "ap": {str(k): v for k, v in self.ap.items()},
            "n_frames": self.n_frames,
            "n_gt": self.n_gt,
            "n_pred": self.n_pred,
            "n_frames_total": self.n_frames_total,
            "n_gt_total": self.n_gt_total,
            "n_pred_total": self.n_pred_total,
            "skipped_sequences": [str(s) for s in self.skipped_sequences],
        }


def _threshold_keys(thresholds: Sequence[float], relative: bool) -> tuple[float, ...]:
    try:
        values = [float(t) for t in thresholds]
    except (TypeError, ValueError):
        raise ConfigError(f"Thresholds must be numbers; got {thresholds!r}.") from None
    if not values:
        raise ConfigError("At least one distance threshold is needed.")
    if not all(np.isfinite(v) and v >= 0 for v in values):
        raise ConfigError(f"Thresholds must be finite and >= 0; got {values}.")
    if len(set(values)) != len(values):
        raise ConfigError(f"Thresholds must be distinct; got {values}.")
    if relative and max(values) >= 1:
        raise ConfigError(
            f"Relative thresholds are fractions of the shorter side (< 1); got {values}."
        )
    return tuple(int(v) if (not relative and v.is_integer()) else v for v in values)


def _select_frames(
    frames: list[Frame], mode: str
) -> tuple[list[Frame], dict[Key, SequenceSummary], list[Key]]:
    """Frames that enter the evaluation, per-sequence summaries, and skipped sequences."""
    by_seq: dict[tuple[int, int | str], list[Frame]] = {}
    for f in frames:
        by_seq.setdefault(sort_key(f.sequence), []).append(f)
    evaluated: list[Frame] = []
    summaries: dict[Key, SequenceSummary] = {}
    skipped: list[Key] = []
    for key in sorted(by_seq):
        fs = sorted(by_seq[key], key=lambda f: sort_key(f.frame))
        seq = fs[0].sequence
        if mode == "toolkit":
            with_gt = [f for f in fs if len(f.gt)]
            if with_gt:
                lo, hi = sort_key(with_gt[0].frame), sort_key(with_gt[-1].frame)
                has_det = any(len(f.pred) and lo <= sort_key(f.frame) <= hi for f in fs)
            else:
                has_det = False
            chosen = with_gt if has_det else []
            if with_gt and not has_det:
                skipped.append(seq)
        else:
            chosen = fs
        evaluated.extend(chosen)
        summaries[seq] = SequenceSummary(
            sequence=seq,
            n_frames=len(chosen),
            n_gt=sum(len(f.gt) for f in chosen),
            n_pred=sum(len(f.pred) for f in chosen),
            evaluated=bool(chosen),
        )
    return evaluated, summaries, skipped


def _frame_taus(evaluated: list[Frame], fractions: tuple[float, ...]) -> np.ndarray:
    """(T, G) pixel thresholds: each fraction times each frame's shorter side."""
    shorter = np.empty(len(evaluated))
    for g, f in enumerate(evaluated):
        if f.image_size is None:
            raise DataError(
                f"{f.label}: relative thresholds need the image size; give Frame(image_size=(w, h))."
            )
        shorter[g] = min(f.image_size)
    return np.asarray(fractions, dtype=np.float64)[:, None] * shorter[None, :]


def _pool(
    evaluated: list[Frame], toolkit: bool, seq_codes: dict[object, int]
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """All evaluated detections (per frame in matching order) and GT points, concatenated,
    with their frame (group) and sequence codes."""
    det_xy, det_conf, det_group, det_seq = (
        [np.zeros((0, 2))],
        [np.zeros(0)],
        [np.zeros(0, np.int64)],
        [np.zeros(0, np.int64)],
    )
    gt_xy, gt_group = [np.zeros((0, 2))], [np.zeros(0, np.int64)]
    for g, f in enumerate(evaluated):
        conf = f.pred[:, 2]
        if toolkit:  # the 20 x 20 box clamped at 0, its centre; negative scores clamped too
            xy = np.maximum(0.0, f.pred[:, :2] - TOOLKIT_HALF_BOX) + TOOLKIT_HALF_BOX
            conf = np.maximum(0.0, conf)
            order = np.argsort(conf, kind="stable")[::-1]
        else:
            xy = f.pred[:, :2]
            order = np.argsort(-conf, kind="stable")
        det_xy.append(xy[order])
        det_conf.append(conf[order])
        det_group.append(np.full(len(order), g, dtype=np.int64))
        det_seq.append(np.full(len(order), seq_codes[sort_key(f.sequence)], dtype=np.int64))
        gt_xy.append(f.gt)
        gt_group.append(np.full(len(f.gt), g, dtype=np.int64))
    dets = {
        "xy": np.concatenate(det_xy),
        "conf": np.concatenate(det_conf),
        "group": np.concatenate(det_group),
        "seq": np.concatenate(det_seq),
    }
    return dets, {"xy": np.concatenate(gt_xy), "group": np.concatenate(gt_group)}


@dataclass(frozen=True)
class RankedMatches:
    """The matching behind one L-AP evaluation, pooled and ranked by confidence.

    ``tp`` is (T, N): whether the detection at each rank is a true positive at each threshold;
    ``frame`` (N,) the index into ``evaluated`` of the frame that detection came from;
    ``n_gt_per_frame`` (G,) the GT points of each evaluated frame; ``block_ends`` the ranks at
    which the precision-recall curve has an operating point (``None``: after every detection,
    the toolkit; strict mode: the last detection of each run of equal confidences). Scores with
    other weights per frame (a bootstrap) come from these arrays without matching again.
    """

    keys: tuple[float, ...]
    tp: np.ndarray
    frame: np.ndarray
    n_gt_per_frame: np.ndarray
    block_ends: np.ndarray | None
    evaluated: tuple[Frame, ...]
    frames: tuple[Frame, ...]
    summaries: dict[Key, SequenceSummary]
    skipped: tuple[Key, ...]
    sequence: np.ndarray  # (N,) sequence code of each ranked detection (codes follow summaries)


def rank_matches(
    frames: Iterable[Frame],
    thresholds: Sequence[float] | None = None,
    mode: Mode = "toolkit",
    relative: bool = False,
) -> RankedMatches:
    """Select the frames, match every detection at every threshold, and rank them (see
    :func:`evaluate_lap` for the arguments and the module docstring for the protocol)."""
    if mode not in MODES:
        raise ConfigError(f"Unknown L-AP mode {mode!r}; choose one of {MODES}.")
    frames = check_unique(frames)
    evaluated, summaries, skipped = _select_frames(frames, mode)
    if thresholds is None:
        if not relative:
            thresholds = DEFAULT_THRESHOLDS
        elif mode == "strict":
            thresholds = STRICT_RELATIVE_FRACTIONS
        else:
            sizes = [f.image_size for f in frames if f.image_size is not None]
            thresholds = toolkit_relative_fractions(sizes[0] if sizes else (3840, 2160))
    keys = _threshold_keys(thresholds, relative)
    taus = _frame_taus(evaluated, keys) if relative else np.asarray(keys, dtype=np.float64)

    toolkit = mode == "toolkit"
    seq_codes = {sort_key(seq): c for c, seq in enumerate(summaries)}
    dets, gts = _pool(evaluated, toolkit, seq_codes)
    tp = sequential_greedy_match(
        dets["xy"],
        dets["group"],
        gts["xy"],
        gts["group"],
        taus,
        gt_tie="later" if toolkit else "earlier",
    )
    conf = dets["conf"]
    rank = np.argsort(-conf, kind="stable")
    ends = None
    if not toolkit and len(rank):  # strict mode: a run of equal confidences is one operating point
        ranked_conf = conf[rank]
        ends = np.flatnonzero(np.append(ranked_conf[1:] != ranked_conf[:-1], True))
    return RankedMatches(
        keys=keys,
        tp=tp[:, rank],
        frame=dets["group"][rank],
        n_gt_per_frame=np.bincount(gts["group"], minlength=len(evaluated)).astype(np.int64),
        block_ends=ends,
        evaluated=tuple(evaluated),
        frames=tuple(frames),
        summaries=summaries,
        skipped=tuple(skipped),
        sequence=dets["seq"][rank],
    )


def evaluate_lap(
    frames: Iterable[Frame],
    thresholds: Sequence[float] | None = None,
    mode: Mode = "toolkit",
    relative: bool = False,
    per_sequence: bool = False,
) -> LapResult:
    """L-AP at each threshold and L-mAP (their mean), in percent.

    ``thresholds`` are pixels (default 1..25) or, with ``relative=True``, fractions of each
    frame's shorter side (default: the toolkit's set for toolkit mode, 0.5..3 % for strict).
    ``mode`` is ``"toolkit"`` (the published protocol, quirks included) or ``"strict"``; see
    the module docstring. ``per_sequence=True`` also computes AP per sequence.
    """
    ranked = rank_matches(frames, thresholds, mode, relative)
    keys, tp, summaries = ranked.keys, ranked.tp, dict(ranked.summaries)
    conf_ends = ranked.block_ends

    def curve(idx: np.ndarray, n_gt: int) -> dict[float, float]:
        ends = None
        if conf_ends is not None and len(idx):
            # operating points of the subset: the last of its detections in each block
            block = np.searchsorted(conf_ends, idx)
            ends = np.flatnonzero(np.append(block[1:] != block[:-1], True))
        return {k: ap_from_ranked(tp[t, idx], n_gt, ends) for t, k in enumerate(keys)}

    n_gt, n_pred = int(ranked.n_gt_per_frame.sum()), tp.shape[1]
    ap = curve(np.arange(n_pred), n_gt)
    if per_sequence:
        for code, (seq, s) in enumerate(list(summaries.items())):
            if s.evaluated:
                s_ap = curve(np.flatnonzero(ranked.sequence == code), s.n_gt)
                summaries[seq] = replace(s, ap=s_ap, lmap=fmean(s_ap.values()))

    frames = ranked.frames
    return LapResult(
        mode=mode,
        relative=relative,
        thresholds=keys,
        ap=ap,
        lmap=fmean(ap.values()),
        n_frames=len(ranked.evaluated),
        n_gt=n_gt,
        n_pred=n_pred,
        n_frames_total=len(frames),
        n_gt_total=sum(len(f.gt) for f in frames),
        n_pred_total=sum(len(f.pred) for f in frames),
        skipped_sequences=ranked.skipped,
        sequences=summaries,
    )
