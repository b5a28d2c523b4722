"""Held-out twins: give a held-out-style sequence as many labelled heads as its in-style twin.

A held-out sequence has its twin's altitude and crowd size (``target_count``), but it draws its
own world, camera path and crowd, and how many of the sequence's people a frame shows varies a
lot from one draw to the next (whether a dense crowd lands in the view, how much of the world is
built over). Twelve pairs are too few for that to average out: on the quickstart set the
held-out frames held a third fewer heads than the in-style test frames. So a held-out sequence
counts its twin's labelled heads (all frames together) and matches them: it samples its crowd,
grows the crowd size while it shows fewer heads than the twin's, then keeps a random subset of
its people whose labelled heads add up to the twin's (the closest count).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import cv2
import numpy as np

from dotloc.data.synthetic.camera import CameraPose, view_to_world, world_to_view
from dotloc.data.synthetic.crowd import Crowd, head_positions

MAX_ATTEMPTS = 8  # crowd sizes tried before taking the largest


def labelled_heads(heads: np.ndarray, occluded: np.ndarray, view: tuple[int, int]) -> np.ndarray:
    """Indices of the heads (N, 2, view pixels) that are labelled: centre inside
    [0, w-1] x [0, h-1] and not under an occluder (``occluded`` (h, w), the view's mask)."""
    w, h = view
    inside = (
        (heads[:, 0] >= 0) & (heads[:, 0] <= w - 1) & (heads[:, 1] >= 0) & (heads[:, 1] <= h - 1)
    )
    idx = np.nonzero(inside)[0]
    cols = np.round(heads[idx, 0]).astype(np.int64)
    rows = np.round(heads[idx, 1]).astype(np.int64)
    return idx[occluded[rows, cols] == 0]


def occluder_view(occluder: np.ndarray, pose: CameraPose, view: tuple[int, int]) -> np.ndarray:
    """The world's occluder mask seen in the view of ``pose`` (what the renderer masks with)."""
    return cv2.warpAffine(
        occluder,
        view_to_world(pose, view),
        view,
        flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
        borderValue=0,
    )


def labelled_matrix(
    crowd: Crowd, poses: Sequence[CameraPose], occluded: Sequence[np.ndarray], view: tuple[int, int]
) -> np.ndarray:
    """(F, N) bool: whether person ``n`` is labelled in frame ``f`` (no drawing needed)."""
    seen = np.zeros((len(poses), len(crowd)), bool)
    if len(crowd) == 0:
        return seen
    for t, (pose, mask) in enumerate(zip(poses, occluded)):
        body = world_to_view(crowd.positions(t), pose, view)
        heads = head_positions(body, crowd.heading - pose.angle, crowd.head_offset)
        seen[t, labelled_heads(heads, mask, view)] = True
    return seen


def match_crowd(
    sample: Callable[[int], Crowd],
    count: Callable[[Crowd], np.ndarray],
    total: int,
    target: int,
    cap: int,
    rng: np.random.Generator,
) -> Crowd:
    """A crowd whose labelled heads, summed over the frames, come closest to ``total``.

    ``sample(n)`` draws a crowd of about ``n`` people per view (the same random stream every
    call), ``count(crowd)`` is its (F, N) labelled matrix (:func:`labelled_matrix`). The crowd
    size starts at ``target`` and grows (at most to ``cap``) while the crowd shows fewer than
    ``total`` heads; then people are dropped in an order drawn from ``rng`` down to the prefix
    that comes closest (ties: the longest).
    """
    crowd = sample(target)
    seen = count(crowd)
    for _ in range(MAX_ATTEMPTS - 1):
        have = int(seen.sum())
        if have >= total or target >= cap:
            break
        grow = min(4.0, 1.1 * total / have) if have else 2.0
        target = min(cap, max(target + 1, math.ceil(target * grow)))
        crowd = sample(target)
        seen = count(crowd)
    order = rng.permutation(len(crowd))
    reached = np.concatenate([[0], np.cumsum(seen[:, order].sum(axis=0))])
    miss = np.abs(reached - total)
    keep = int(np.nonzero(miss == miss.min())[0][-1])
    return crowd.subset(np.sort(order[:keep]))
