"""The toolkit's per-frame matching, vectorised: detections in turn take the nearest free GT point.

The L-AP protocol matches the detections of a frame one after the other (highest confidence
first); each takes the nearest ground-truth point not yet taken whose distance is within the
threshold. Done literally this is a Python loop over detections x GT points per frame and per
threshold. Here it is computed exactly, for all frames at once, in rounds:

- candidate pairs (detection, GT) within the largest threshold come from one KD-tree query
  (frames are kept apart by a third coordinate, so no pair crosses frames);
- in a round every unresolved detection proposes its best free candidate; a proposal is final
  when no earlier unresolved detection of the frame still has that GT point among its free
  candidates (nothing before it can take the point, and everything better is already taken).
  The earliest unresolved detection of every frame always succeeds, so rounds end; each round
  drops the pairs of resolved detections and taken GT points. When a round resolves fewer
  detections than a tenth of the pairs left (long chains of conflicts in dense crowds at
  large thresholds), the remaining detections are finished by the literal loop over their
  candidate lists, which is cheaper there.

Detections with no free candidate are false positives. The result equals the sequential loop
(tested against a literal loop).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.spatial import cKDTree

GtTie = Literal["later", "earlier"]
LOOP_SWITCH_RATIO = 0.1


def pair_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Euclidean distances of row-aligned points, ``sqrt(dx**2 + dy**2)`` as scipy's cdist."""
    dx = a[:, 0] - b[:, 0]
    dy = a[:, 1] - b[:, 1]
    return np.sqrt(dx * dx + dy * dy)


def candidate_pairs(
    det_xy: np.ndarray,
    det_group: np.ndarray,
    gt_xy: np.ndarray,
    gt_group: np.ndarray,
    radius: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All (detection, GT) pairs of the same group (frame) within ``radius``, with distances.

    Returns int64 index arrays ``i`` (into ``det_xy``), ``j`` (into ``gt_xy``) and the distances,
    computed as :func:`pair_distances`, all ``<= radius``.
    """
    empty = np.zeros(0, dtype=np.int64)
    if len(det_xy) == 0 or len(gt_xy) == 0 or not radius >= 0:
        return empty, empty.copy(), np.zeros(0)
    # no pair is farther apart than the diagonal of all points: a larger radius finds nothing more
    lo = np.minimum(det_xy[:, :2].min(axis=0), gt_xy[:, :2].min(axis=0))
    hi = np.maximum(det_xy[:, :2].max(axis=0), gt_xy[:, :2].max(axis=0))
    diagonal = float(np.hypot(*(hi - lo)))
    query = min(float(radius), diagonal) * (1 + 1e-9) + 1e-9
    spacing = 2.0 * query + 1.0
    a = np.column_stack([det_xy[:, :2], det_group.astype(np.float64) * spacing])
    b = np.column_stack([gt_xy[:, :2], gt_group.astype(np.float64) * spacing])
    found = cKDTree(a).sparse_distance_matrix(cKDTree(b), query, output_type="ndarray")
    i = found["i"].astype(np.int64)
    j = found["j"].astype(np.int64)
    same = det_group[i] == gt_group[j]
    i, j = i[same], j[same]
    d = pair_distances(det_xy[i], gt_xy[j])
    keep = d <= radius
    return i[keep], j[keep], d[keep]


def _finish_in_order(pi: np.ndarray, pj: np.ndarray, tp: np.ndarray, gt_taken: np.ndarray) -> None:
    """The literal loop over the detections that still have pairs, in order (long chains)."""
    if len(pi) == 0:
        return
    starts = np.flatnonzero(np.concatenate(([True], pi[1:] != pi[:-1])))
    ends = np.append(starts[1:], len(pi))
    taken = gt_taken.tolist()
    cand = pj.tolist()
    for det, s, e in zip(pi[starts].tolist(), starts.tolist(), ends.tolist()):
        for g in cand[s:e]:
            if not taken[g]:
                taken[g] = True
                tp[det] = True
                break


def _greedy_rounds(pi: np.ndarray, pj: np.ndarray, n_det: int, n_gt: int) -> np.ndarray:
    """Sequential greedy over pairs sorted by (detection, preference); returns TP flags."""
    tp = np.zeros(n_det, dtype=bool)
    det_done = np.zeros(n_det, dtype=bool)
    gt_taken = np.zeros(n_gt, dtype=bool)
    first_det = np.empty(n_gt, dtype=np.int64)
    while len(pi):
        head = np.ones(len(pi), dtype=bool)
        head[1:] = pi[1:] != pi[:-1]
        prop_i, prop_j = pi[head], pj[head]
        # the earliest unresolved detection that still has each GT point as a free candidate
        first_det[pj] = n_det
        np.minimum.at(first_det, pj, pi)
        ok = first_det[prop_j] == prop_i
        acc_i, acc_j = prop_i[ok], prop_j[ok]
        tp[acc_i] = True
        det_done[acc_i] = True
        gt_taken[acc_j] = True
        keep = ~(det_done[pi] | gt_taken[pj])
        pi, pj = pi[keep], pj[keep]
        if len(acc_i) < LOOP_SWITCH_RATIO * len(pi):
            # long chains of conflicts (dense crowds, large thresholds) resolve few detections
            # per round for many pairs handled; the rest is cheaper as the literal loop
            _finish_in_order(pi, pj, tp, gt_taken)
            break
    return tp


def sequential_greedy_match(
    det_xy: np.ndarray,
    det_group: np.ndarray,
    gt_xy: np.ndarray,
    gt_group: np.ndarray,
    thresholds: np.ndarray,
    gt_tie: GtTie = "later",
) -> np.ndarray:
    """True-positive flags of the sequential greedy matching at every threshold.

    Detections are processed in their row order within each group (sort them by confidence
    first); each takes the nearest free GT point of its group with distance ``<= threshold``;
    equally near GT points go to the ``"later"`` (higher index, as the toolkit) or ``"earlier"``
    one. ``thresholds`` is (T,) in pixels, or (T, G) with one value per group. Returns a bool
    array (T, n_det).
    """
    det_group = np.asarray(det_group, dtype=np.int64)
    gt_group = np.asarray(gt_group, dtype=np.int64)
    taus = np.asarray(thresholds, dtype=np.float64)
    n_det, n_gt = len(det_xy), len(gt_xy)
    out = np.zeros((len(taus), n_det), dtype=bool)
    if n_det == 0 or n_gt == 0 or len(taus) == 0:
        return out
    i, j, d = candidate_pairs(det_xy, det_group, gt_xy, gt_group, float(np.max(taus)))
    tie = -j if gt_tie == "later" else j
    order = np.lexsort((tie, d, i))
    i, j, d = i[order], j[order], d[order]
    full = (i, j, d, det_group[i])
    # largest threshold first: when thresholds nest, each one's pairs are a subset of the
    # previous one's, so the candidate list shrinks instead of being filtered from scratch
    by_size = sorted(range(len(taus)), key=lambda t: -float(np.max(taus[t])))
    current, prev = full, None
    for t in by_size:
        tau = taus[t]
        if prev is not None and not np.all(tau <= prev):
            current = full
        current = candidate_subset(*current, tau)
        out[t] = _greedy_rounds(current[0], current[1], n_det, n_gt)
        prev = tau
    return out


def candidate_subset(
    i: np.ndarray, j: np.ndarray, d: np.ndarray, g: np.ndarray, tau: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pairs with distance ``<= tau`` (a scalar or one value per group), order kept."""
    tau = np.asarray(tau)
    keep = d <= (tau if tau.ndim == 0 else tau[g])
    return i[keep], j[keep], d[keep], g[keep]
