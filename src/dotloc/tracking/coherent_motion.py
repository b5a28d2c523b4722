"""Coherent motion: a first velocity for tracks seen once, from how their neighbours move.

A track seen in one frame has no velocity. Predicting it where it was (zero velocity) fails
for walkers at one frame per second: a walker steps 30-40 px between frames, out of the gate,
and in a walking group the person behind steps into the spot, so the new track takes the
wrong person. People who walk together move by the same step, and people who stand move by
none, so the step that explains the most of the neighbourhood is the best guess:

for each track seen once (position ``p``), the candidate steps are zero and ``d - p`` for every
*free* detection ``d`` within ``search`` pixels (free: not within ``support`` of a confirmed
track's prediction, so a confirmed neighbour's detection is never the candidate). A step ``v``
scores one for the track itself and for each other track seen once within ``search`` that has
a free detection within ``support`` of its position + ``v``, and one for each confirmed track
within ``search`` whose velocity is within ``support`` of ``v``; a small penalty for the
length of ``v`` breaks ties towards standing still. The best step moves the prediction;
association then proceeds as usual (the gate, the costs), so a wrong guess costs no more than
the zero guess did.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def coherent_steps(
    fresh: np.ndarray,
    detections: np.ndarray,
    confirmed: np.ndarray,
    confirmed_velocity: np.ndarray,
    search: float,
    support: float,
) -> np.ndarray:
    """The step (F, 2) in pixels of each track seen once, at ``fresh`` (F, 2).

    ``detections`` (D, 2) are this frame's points; ``confirmed`` (K, 2) the predictions of the
    tracks with a velocity and ``confirmed_velocity`` (K, 2) their velocities, all in the
    current frame's pixels. ``search``: how far a person walks between frames; ``support``:
    how far a step may miss and still count (jitter and sway).
    """
    fresh = np.asarray(fresh, float).reshape(-1, 2)
    steps = np.zeros_like(fresh)
    det = np.asarray(detections, float).reshape(-1, 2)
    if len(fresh) == 0 or len(det) == 0:
        return steps
    confirmed = np.asarray(confirmed, float).reshape(-1, 2)
    confirmed_velocity = np.asarray(confirmed_velocity, float).reshape(-1, 2)
    free = np.ones(len(det), bool)
    if len(confirmed):
        near, _ = cKDTree(confirmed).query(det, distance_upper_bound=support)
        free = ~np.isfinite(near)
    free_det = det[free]
    if len(free_det) == 0:
        return steps
    det_tree = cKDTree(free_det)
    fresh_tree = cKDTree(fresh)
    conf_tree = cKDTree(confirmed) if len(confirmed) else None
    for i, p in enumerate(fresh):
        cand = free_det[det_tree.query_ball_point(p, r=search)] - p
        cand = np.concatenate([np.zeros((1, 2)), cand])
        mates = fresh[fresh_tree.query_ball_point(p, r=search)]  # includes the track itself
        # for each candidate step and mate: is there a free detection where the step takes it?
        moved = mates[None, :, :] + cand[:, None, :]
        dist, _ = det_tree.query(moved.reshape(-1, 2), distance_upper_bound=support)
        score = np.isfinite(dist).reshape(len(cand), len(mates)).sum(1).astype(float)
        if conf_tree is not None:
            idx = conf_tree.query_ball_point(p, r=search)
            if idx:
                v = confirmed_velocity[idx]
                score += (np.hypot(*(cand[:, None, :] - v[None]).transpose(2, 0, 1)) <= support).sum(1)
        score -= 0.5 * np.hypot(cand[:, 0], cand[:, 1]) / max(search, 1e-9)
        steps[i] = cand[int(np.argmax(score))]
    return steps
