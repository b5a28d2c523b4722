"""Minimum-cost one-to-one assignment among candidate pairs, solved per connected group.

The tracker's association (:mod:`dotloc.tracking.tracker`) gives only the pairs within each
track's gate; :func:`assign_pairs` splits them into connected groups (tracks and detections
linked by a candidate pair) and solves each group with ``scipy.optimize.linear_sum_assignment``:
the same optimum as one dense Hungarian problem, and fast with a thousand people in a frame.
:func:`unique_pairs` keeps only the unambiguous pairs (the tracker's matching cascade).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

_FORBIDDEN = 1e9

def assign_pairs(
    rows: np.ndarray,
    cols: np.ndarray,
    cost: np.ndarray,
    n_rows: int,
    n_cols: int,
    unmatched: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Minimum-cost one-to-one assignment among candidate pairs, solved per connected group.

    ``unmatched`` (one value per row, or ``None``):

    * ``None``: maximises the number of pairs first, then minimises their total cost, as a
      dense Hungarian problem with forbidden entries does (the original tracker). In a dense
      crowd this chains: a track whose person walked out of its gate takes a neighbour's
      detection so that one more pair is made, and the neighbour takes the next one's.
    * per-row costs ``u``: leaving track ``i`` and a detection unmatched costs ``u[i]``, so a
      pair is made only where it lowers the total cost: a track takes another's detection only
      if that is cheaper than both staying unmatched. Solved as the same rectangular problem
      with every non-candidate entry of row ``i`` at ``u[i]`` (a pair at that cost is the same
      as none).
    """
    empty = np.zeros(0, dtype=int)
    if unmatched is not None and rows.size:
        cheaper = cost < np.asarray(unmatched, float)[rows]
        rows, cols, cost = rows[cheaper], cols[cheaper], cost[cheaper]
    if rows.size == 0:
        return empty, empty
    graph = coo_matrix(
        (np.ones(rows.size), (rows, n_rows + cols)), shape=(n_rows + n_cols, n_rows + n_cols)
    )
    _, label = connected_components(graph, directed=False)
    group = label[rows]
    size = np.bincount(group)
    alone = size[group] == 1  # a pair that shares its track and detection with no other pair
    out_r, out_c = [rows[alone]], [cols[alone]]
    shared = np.nonzero(~alone)[0]
    order = shared[np.argsort(group[shared], kind="stable")]
    cuts = np.flatnonzero(np.diff(group[order])) + 1
    for part in np.split(order, cuts) if order.size else []:
        r, c, d = rows[part], cols[part], cost[part]
        ur, ri = np.unique(r, return_inverse=True)
        uc, ci = np.unique(c, return_inverse=True)
        if unmatched is None:
            dense = np.full((len(ur), len(uc)), _FORBIDDEN)
        else:
            dense = np.repeat(np.asarray(unmatched, float)[ur][:, None], len(uc), axis=1)
        dense[ri, ci] = d
        a, b = linear_sum_assignment(dense)
        candidate = np.zeros(dense.shape, bool)
        candidate[ri, ci] = True
        keep = candidate[a, b]
        out_r.append(ur[a[keep]])
        out_c.append(uc[b[keep]])
    return np.concatenate(out_r), np.concatenate(out_c)


def unique_pairs(
    points: np.ndarray, candidates: np.ndarray, gates: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (row of ``points``, row of ``candidates``) within ``gates[row]`` of each other
    where each is the other's only candidate (an unambiguous match)."""
    empty = np.zeros(0, dtype=int)
    if len(points) == 0 or len(candidates) == 0:
        return empty, empty
    d = np.hypot(*(points[:, None, :2] - candidates[None, :, :2]).transpose(2, 0, 1))
    ok = d <= np.asarray(gates, float)[:, None]
    unique = ok & (ok.sum(1, keepdims=True) == 1) & (ok.sum(0, keepdims=True) == 1)
    return np.nonzero(unique)
