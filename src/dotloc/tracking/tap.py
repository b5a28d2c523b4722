"""T-AP@tau and T-mAP: DroneCrowd's trajectory-level average precision.

As the DroneCrowd MOT toolkit computes it (VisDrone/DroneCrowd,
``STNNet/DroneCrowd-MOT-toolkit/evaluateTrackA.m``, ``eval/calcAP.m``, ``eval/VOCap.m``):

1. A predicted track's score is the mean confidence of its rows. Per sequence, predicted tracks
   are sorted by score, highest first (stable: ties keep increasing-id order).
2. A predicted track ``m`` and a GT track ``n`` overlap by ``ov = matched / union``: ``matched``
   is the number of ``m``'s rows whose frame ``n`` also has and whose point lies within 25 px
   of ``n``'s (the toolkit compares the centres of equal 20 x 20 boxes: the points);
   ``union`` is the number of distinct frames where either exists.
3. For each threshold tau in (0.10, 0.15, 0.20), in score order, ``m`` takes the GT track not
   yet taken (at that tau) with the largest ``ov >= tau`` (the first in GT order on ties): a
   true positive; with none it is a false positive.
4. All sequences' tracks are pooled and stably sorted by score; precision ``TP / (TP + FP)``,
   recall ``TP / #GT tracks``, and AP is VOC's all-point interpolated area (``VOCap.m``, the
   area L-AP takes too: :func:`dotloc.evaluation.lap.voc_ap`), x 100.

T-AP@10, @15, @20 are AP at tau = 0.10, 0.15, 0.20; T-mAP is their mean.

Quirk reproduced on request: the toolkit hard-codes ``num_imgs = 300`` (DroneCrowd's clip
length), so GT rows after frame 300 make no GT track; ``n_frames=300`` does the same, the
default (``None``) uses each sequence's own length. GT tracks are taken in order of first
appearance (frame, then row order), as the toolkit builds them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from dotloc.evaluation.lap import voc_ap
from dotloc.tracking.mot import TrackSet

TAP_THRESHOLDS = (0.10, 0.15, 0.20)
TAP_DISTANCE = 25.0


@dataclass
class TrackAP:
    """T-AP per overlap threshold (x 100), T-mAP, and the counts behind them."""

    ap: dict[float, float]
    t_map: float
    n_gt_tracks: int
    n_pred_tracks: int

    def as_dict(self) -> dict[str, float]:
        """``{"t_map": ..., "t_ap_10": ..., ...}`` (keys from tau x 100)."""
        out = {"t_map": self.t_map}
        out.update({f"t_ap_{round(t * 100)}": v for t, v in self.ap.items()})
        return out


def _gt_tracks(gt: TrackSet, n_frames: int | None) -> tuple[np.ndarray, np.ndarray]:
    """GT rows kept (frame <= n_frames) and, per row, its GT track index (first-appearance order)."""
    rows = gt.rows
    if n_frames is not None:
        rows = rows[rows[:, 0] <= n_frames]
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    _, first, inverse = np.unique(rows[:, 1], return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rows, rank[inverse]


def _sequence_tp(
    gt: TrackSet,
    pred: TrackSet,
    thresholds: tuple[float, ...],
    distance: float,
    n_frames: int | None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """Scores (sorted, highest first) and TP flags (n_thr, n_pred) of one sequence's tracks."""
    g_rows, g_track = _gt_tracks(gt, n_frames)
    n_gt = int(g_track.max()) + 1 if len(g_track) else 0
    p_ids, p_track = np.unique(pred.rows[:, 1], return_inverse=True)
    n_pred = len(p_ids)
    if n_pred == 0:
        return np.zeros(0), np.zeros((len(thresholds), 0), bool), n_gt
    scores = np.bincount(p_track, weights=pred.rows[:, 4], minlength=n_pred) / np.bincount(
        p_track, minlength=n_pred
    )
    order = np.argsort(-scores, kind="stable")
    tp = np.zeros((len(thresholds), n_pred), bool)
    if n_gt == 0:
        return scores[order], tp, 0
    # matched rows per (pred track, gt track) pair, frame by frame
    pair_keys = []
    g_frames = g_rows[:, 0].astype(np.int64)
    p_frames = pred.rows[:, 0].astype(np.int64)
    for t in np.intersect1d(np.unique(g_frames), np.unique(p_frames)):
        gi = np.nonzero(g_frames == t)[0]
        pi = np.nonzero(p_frames == t)[0]
        hits = cKDTree(g_rows[gi, 2:4]).query_ball_point(pred.rows[pi, 2:4], r=distance)
        for k, near in zip(pi, hits, strict=True):
            if near:
                pair_keys.append(p_track[k] * n_gt + g_track[gi[np.asarray(near)]])
    if not pair_keys:
        return scores[order], tp, n_gt
    keys, matched = np.unique(np.concatenate(pair_keys), return_counts=True)
    pm, gm = keys // n_gt, keys % n_gt
    # union of frames = |pred frames| + |gt frames| - |common frames|
    length = int(max(g_frames.max(), p_frames.max())) + 1
    presence = np.zeros((n_gt, length), bool)
    presence[g_track, g_frames] = True
    p_len = np.bincount(p_track, minlength=n_pred)
    g_len = presence.sum(axis=1)
    common = np.array(
        [presence[g, p_frames[p_track == p]].sum() for p, g in zip(pm, gm, strict=True)]
    )
    overlap = matched / (p_len[pm] + g_len[gm] - common)
    cands: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for p in np.unique(pm):
        sel = pm == p
        by_gt = np.argsort(gm[sel], kind="stable")
        cands[int(p)] = (gm[sel][by_gt], overlap[sel][by_gt])
    for o, tau in enumerate(thresholds):
        taken = np.zeros(n_gt, bool)
        for rank, p in enumerate(order):
            if int(p) not in cands:
                continue
            g, ov = cands[int(p)]
            ok = (~taken[g]) & (ov >= tau)
            if ok.any():
                best = g[ok][np.argmax(ov[ok])]  # first maximum: lowest GT index on ties
                taken[best] = True
                tp[o, rank] = True
    return scores[order], tp, n_gt


def track_ap(
    gt: list[TrackSet],
    pred: list[TrackSet],
    thresholds: tuple[float, ...] = TAP_THRESHOLDS,
    distance: float = TAP_DISTANCE,
    n_frames: int | None = None,
) -> TrackAP:
    """T-AP at each overlap threshold and T-mAP over all sequences (see the module docs)."""
    all_scores, all_tp, n_gt_total = [], [], 0
    for g, p in zip(gt, pred, strict=True):
        scores, tp, n_gt = _sequence_tp(g, p, tuple(thresholds), float(distance), n_frames)
        all_scores.append(scores)
        all_tp.append(tp)
        n_gt_total += n_gt
    scores = np.concatenate(all_scores) if all_scores else np.zeros(0)
    tp = np.concatenate(all_tp, axis=1) if all_tp else np.zeros((len(thresholds), 0), bool)
    order = np.argsort(-scores, kind="stable")
    ap = {}
    for o, tau in enumerate(thresholds):
        if n_gt_total == 0:
            ap[float(tau)] = float("nan")
            continue
        hits = tp[o, order].astype(float)
        ctp = np.cumsum(hits)
        cfp = np.cumsum(1.0 - hits)
        recall = ctp / n_gt_total
        precision = ctp / np.maximum(ctp + cfp, 1e-12)
        ap[float(tau)] = 100.0 * voc_ap(recall, precision)
    t_map = float(np.mean(list(ap.values()))) if ap else float("nan")
    return TrackAP(ap, t_map, n_gt_total, len(scores))
