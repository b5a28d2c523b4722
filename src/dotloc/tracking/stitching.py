"""Offline track stitching: one id per person over the whole flight, for the unique-people count.

An online tracker loses a person it misses for longer than it may coast, or who leaves the view
and comes back, and gives them a new id: each such break is an ID switch and one person too
many in the flight's count. After the flight, :func:`stitch_tracks` links a track that ends to
one that starts soon after where the first was heading, in *flight coordinates*: every frame's
pixels mapped into the first frame's by the accumulated camera motion (:func:`flight_transforms`
of the tracker's frame-to-frame estimates), so a person keeps their place while the drone moves.
With the altitude, distances are in metres on the ground (pixels / ``px_per_m``).

Rules: a track ``a`` that ends at frame ``t1`` may continue into a track ``b`` that starts at
``t0`` with ``1 <= t0 - t1 <= max_gap``; ``b``'s first point must lie within ``radius_m +
speed_mps * gap`` metres (``radius_px + speed_px * gap`` pixels without a scale) of ``a``'s last
point moved on by ``a``'s velocity. Links are taken cheapest first, each track has at most one
successor and one predecessor, and a chain of links becomes one id (its first track's).
``min_length`` and ``min_confidence`` then drop tracks shorter than that many rows or with a
lower mean confidence (tracks of false detections): *death from the detector's confidence*.

With ``long_gap`` (and the altitude), a second pass re-identifies people the drone comes back
over after more than ``max_gap`` frames: a chain of links that ends may continue into one that
starts up to ``long_gap`` frames later within ``long_radius_m + long_drift_mps * gap`` metres
of the first chain's line (fitted over all its rows) extrapolated to the second's start, taken
only where each is the other's best candidate and clearly so (``long_ratio``: the best is at
most that fraction of the next); in a crowd nothing is linked (see :func:`_link_long`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from dotloc.errors import ConfigError
from dotloc.tracking.camera_motion import as_homogeneous


@dataclass(frozen=True)
class StitchOptions:
    """Stitching limits; see the module docs. ``max_gap=0`` links nothing."""

    max_gap: int = 10
    radius_m: float = 1.0
    speed_mps: float = 2.0
    radius_px: float = 20.0
    speed_px: float = 20.0
    frame_interval_s: float = 1.0
    velocity_frames: int = 3
    min_length: int = 1
    min_confidence: float = 0.0
    long_gap: int = 0
    long_radius_m: float = 1.0
    long_drift_mps: float = 0.1
    long_min_rows: int = 3
    long_ratio: float = 0.5
    long_stand_mps: float = 0.25

    def __post_init__(self) -> None:
        if self.max_gap < 0 or self.min_length < 1 or self.velocity_frames < 1:
            raise ConfigError("stitch: max_gap >= 0, min_length >= 1, velocity_frames >= 1.")
        if self.long_gap < 0 or self.long_min_rows < 2:
            raise ConfigError("stitch: long_gap >= 0 and long_min_rows >= 2.")
        if min(self.long_radius_m, self.long_drift_mps, self.long_stand_mps) < 0:
            raise ConfigError(
                "stitch: long_radius_m, long_drift_mps and long_stand_mps must be >= 0; got "
                f"{self.long_radius_m}, {self.long_drift_mps}, {self.long_stand_mps}."
            )
        if not 0.0 < self.long_ratio <= 1.0:
            raise ConfigError(f"stitch: long_ratio must lie in (0, 1]; got {self.long_ratio}.")


def flight_transforms(motions: list[np.ndarray]) -> np.ndarray:
    """(T, 2, 3) maps from frame ``t`` pixels to the first frame's, from frame-to-frame motions.

    ``motions[t]`` maps frame ``t - 1`` pixels to frame ``t`` (``motions[0]`` is ignored), as
    :attr:`dotloc.tracking.tracker.Tracker.last_motion` gives after each update.
    """
    out = np.zeros((len(motions), 2, 3))
    acc = np.eye(3)
    for t, m in enumerate(motions):
        if t > 0:
            acc = acc @ np.linalg.inv(as_homogeneous(m))
        out[t] = acc[:2]
    return out


def to_flight(rows: np.ndarray, transforms: np.ndarray | None) -> np.ndarray:
    """Rows' (x, y) in flight coordinates (``transforms[frame - 1]`` per row)."""
    xy = rows[:, 2:4].astype(float)
    if transforms is None or len(rows) == 0:
        return xy.copy()
    a = transforms[rows[:, 0].astype(int) - 1]
    return np.einsum("nij,nj->ni", a[:, :, :2], xy) + a[:, :, 2]


def stitch_tracks(
    rows: np.ndarray,
    transforms: np.ndarray | None = None,
    px_per_m: float | None = None,
    options: StitchOptions | None = None,
) -> np.ndarray:
    """Rows (frame, id, x, y, conf) with ids of linked tracks merged, weak tracks dropped."""
    opt = options or StitchOptions()
    rows = np.asarray(rows, float).reshape(-1, 5)
    if len(rows) == 0:
        return rows.copy()
    xy = to_flight(rows, transforms)
    order = np.lexsort((rows[:, 0], rows[:, 1]))
    rows, xy = rows[order], xy[order]
    ids, start, counts = np.unique(rows[:, 1], return_index=True, return_counts=True)
    end = start + counts - 1
    first_f, last_f = rows[start, 0], rows[end, 0]
    head, tail = xy[start], xy[end]
    k = np.minimum(counts - 1, opt.velocity_frames)
    back = end - k
    span = np.maximum(rows[end, 0] - rows[back, 0], 1.0)
    vel = np.where(k[:, None] > 0, (xy[end] - xy[back]) / span[:, None], 0.0)
    scale = px_per_m if px_per_m else None
    if scale is not None:
        base = opt.radius_m * scale
        grow = opt.speed_mps * opt.frame_interval_s * scale
    else:
        base, grow = opt.radius_px, opt.speed_px
    links = _candidates(head, tail, vel, first_f, last_f, 1, opt.max_gap, base, grow)
    successor = np.full(len(ids), -1)
    has_pred = np.zeros(len(ids), bool)
    for _, a, b in sorted(links):
        if successor[a] < 0 and not has_pred[b]:
            successor[a] = b
            has_pred[b] = True
    if opt.long_gap > opt.max_gap and scale is not None:
        _link_long(rows, xy, ids, start, counts, successor, has_pred, scale, opt)
    new_id = ids.copy()
    for a in np.nonzero(~has_pred)[0]:
        b = successor[a]
        while b >= 0:
            new_id[b] = ids[a]
            b = successor[b]
    per_row = np.repeat(new_id, counts)
    out = rows.copy()
    out[:, 1] = per_row
    if opt.min_length > 1 or opt.min_confidence > 0:
        _, inv, n = np.unique(per_row, return_inverse=True, return_counts=True)
        mean_conf = np.bincount(inv, weights=out[:, 4]) / n
        good = (n >= opt.min_length) & (mean_conf >= opt.min_confidence)
        out = out[good[inv]]
    return out[np.lexsort((out[:, 1], out[:, 0]))]


def _candidates(
    head: np.ndarray,
    tail: np.ndarray,
    vel: np.ndarray,
    first_f: np.ndarray,
    last_f: np.ndarray,
    min_gap: int,
    max_gap: int,
    base: float,
    grow: float,
) -> list[tuple[float, int, int]]:
    """(cost, a, b) for track ends ``a`` and starts ``b`` with ``min_gap <= gap <= max_gap``
    frames whose start lies within ``base + grow * gap`` of ``a``'s end moved on by its velocity."""
    links: list[tuple[float, int, int]] = []
    if max_gap < min_gap or len(head) < 2:
        return links
    tree = cKDTree(head)
    reach = base + grow * max_gap + np.hypot(*vel.T) * max_gap
    for a in range(len(head)):
        for b in tree.query_ball_point(tail[a], r=float(reach[a])):
            gap = first_f[b] - last_f[a]
            if not min_gap <= gap <= max_gap:
                continue
            d = float(np.hypot(*(head[b] - (tail[a] + vel[a] * gap))))
            if d <= base + grow * gap:
                links.append((d + 1e-3 * gap, a, b))
    return links


def _link_long(
    rows: np.ndarray,
    xy: np.ndarray,
    ids: np.ndarray,
    start: np.ndarray,
    counts: np.ndarray,
    successor: np.ndarray,
    has_pred: np.ndarray,
    scale: float,
    opt: StitchOptions,
) -> None:
    """Re-identification over long gaps (the drone comes back over people it has seen), in place.

    Chains of the short-gap links are the tracks here. A chain's end may continue into a chain's
    start ``max_gap + 1 .. long_gap`` frames later where the second begins within
    ``long_radius_m + long_drift_mps * gap`` metres of where the first was heading (its
    velocity fitted over the whole chain by least squares, so a walker's line is extrapolated,
    not one noisy step; a chain slower than ``long_stand_mps`` is a person standing, placed at
    the mean of its points, since a standing person's fitted drift of a few cm/s extrapolated
    over 30 s would move them by a metre). Both chains need ``long_min_rows`` rows, and a link is taken only where
    it is the only candidate of both ends: in a crowd, where several people could be the one
    seen again, nothing is linked.
    """
    heads = np.nonzero(~has_pred)[0]
    chain_of = np.full(len(ids), -1)
    members: list[list[int]] = []
    for c, a in enumerate(heads):
        chain, b = [], int(a)
        while b >= 0:
            chain.append(b)
            chain_of[b] = c
            b = int(successor[b])
        members.append(chain)
    n = len(members)
    if n < 2:
        return
    first = np.zeros(n)
    last = np.zeros(n)
    head = np.zeros((n, 2))
    tail = np.zeros((n, 2))
    vel = np.zeros((n, 2))
    ok = np.zeros(n, bool)
    stand = opt.long_stand_mps * opt.frame_interval_s * scale  # pixels per frame
    for c, chain in enumerate(members):
        idx = np.concatenate([np.arange(start[t], start[t] + counts[t]) for t in chain])
        f, p = rows[idx, 0], xy[idx]
        order = np.argsort(f, kind="stable")
        f, p = f[order], p[order]
        first[c], last[c], head[c], tail[c] = f[0], f[-1], p[0], p[-1]
        ok[c] = len(f) >= opt.long_min_rows and f[-1] > f[0]
        if ok[c]:
            slope = np.polyfit(f, p, 1)  # (2, 2): slope row, intercept row
            if np.hypot(*slope[0]) < stand:  # standing: where they stand, not a noisy line
                head[c] = tail[c] = p.mean(0)
            else:
                vel[c] = slope[0]
                tail[c] = slope[0] * f[-1] + slope[1]
                head[c] = slope[0] * f[0] + slope[1]
    base = opt.long_radius_m * scale
    grow = opt.long_drift_mps * opt.frame_interval_s * scale
    cands = [
        (d, a, b)
        for d, a, b in _candidates(head, tail, vel, first, last, opt.max_gap + 1, opt.long_gap, base, grow)
        if ok[a] and ok[b]
    ]
    out: dict[int, list[tuple[float, int]]] = {}
    into: dict[int, list[tuple[float, int]]] = {}
    for d, a, b in cands:
        out.setdefault(a, []).append((d, b))
        into.setdefault(b, []).append((d, a))

    def clear(options: list[tuple[float, int]], d: float) -> bool:
        """``d`` is the best of ``options``, and clearly (the ratio test) if there are others."""
        ranked = sorted(x for x, _ in options)
        return ranked[0] >= d and (len(ranked) == 1 or d <= opt.long_ratio * ranked[1])

    for d, a, b in sorted(cands):
        if min(out[a])[1] == b and min(into[b])[1] == a and clear(out[a], d) and clear(into[b], d):
            end_track = members[a][-1]
            successor[end_track] = members[b][0]
            has_pred[members[b][0]] = True
