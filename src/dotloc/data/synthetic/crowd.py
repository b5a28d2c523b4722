"""People: who stands or walks where (groups, queues, dense crowds, walkers) and how they look.

Seen from a nadir drone, a person is a body ellipse (shoulders ~0.45 m across, ~0.25 m deep)
in a clothing colour, legs that show when walking, sometimes a bag, a head disc on top
(hair, a hat or skin) and a shadow cast in the sequence's sun direction whose length follows the
person's height and the sun's elevation. Heads are drawn after every body and shadow, so every
labelled head is visible (from above, heads are the highest point of a crowd); the label is the
head disc's centre, on the same 1/16-pixel grid that OpenCV draws it on.

Positions live in world pixels at frame 0 and move with a per-person velocity (pixels per frame,
one frame per second) plus a small per-frame sway.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from dotloc.data.synthetic import drawing as D

MAX_DENSITY = 2.5  # people per square metre that a view is allowed to hold
MIN_SPACING_M = 0.3  # closest two people's centres may come when placed

_TOPS = np.array(
    [
        (25, 25, 30),
        (40, 40, 50),
        (30, 35, 60),
        (62, 62, 64),
        (70, 50, 40),  # dark
        (232, 232, 230),
        (200, 200, 195),
        (210, 198, 168),  # light
        (200, 40, 40),
        (40, 80, 180),
        (230, 200, 40),
        (40, 140, 60),
        (220, 110, 170),
        (240, 130, 30),
        (120, 60, 150),
        (60, 170, 200),  # saturated
    ],
    np.float64,
)
_TOP_KIND = np.array([0] * 5 + [1] * 3 + [2] * 8)
_LEGS = np.array(
    [(50, 60, 90), (28, 28, 32), (90, 90, 95), (190, 175, 140), (200, 160, 130), (40, 45, 70)],
    np.float64,
)
_HAIR = np.array(
    [(20, 18, 18), (50, 35, 25), (95, 65, 40), (190, 160, 100), (150, 150, 150), (205, 160, 130)],
    np.float64,
)


@dataclass
class Crowd:
    """Every person of one sequence (arrays of length N; ``sway`` is (F, N, 2))."""

    pos0: np.ndarray
    vel: np.ndarray
    sway: np.ndarray
    heading: np.ndarray
    moving: np.ndarray
    shoulder: np.ndarray  # pixels
    depth: np.ndarray  # pixels
    head: np.ndarray  # head diameter, pixels
    height_m: np.ndarray
    top: np.ndarray
    legs: np.ndarray
    hair: np.ndarray
    bag: np.ndarray
    phase: np.ndarray

    def __len__(self) -> int:
        return len(self.pos0)

    def positions(self, t: int) -> np.ndarray:
        """World positions (N, 2) of the body centres at frame ``t``."""
        return self.pos0 + self.vel * t + self.sway[t]

    @classmethod
    def empty(cls, n_frames: int) -> Crowd:
        """A crowd of nobody."""
        z2, z1 = np.zeros((0, 2)), np.zeros(0)
        return cls(
            z2,
            z2,
            np.zeros((n_frames, 0, 2)),
            z1,
            z1.astype(bool),
            z1,
            z1,
            z1,
            z1,
            np.zeros((0, 3)),
            np.zeros((0, 3)),
            np.zeros((0, 3)),
            z1.astype(bool),
            z1,
        )


def view_capacity(view_size: tuple[int, int], px_per_m: float) -> int:
    """How many people fit into one view at ``MAX_DENSITY``."""
    w, h = view_size
    return int(MAX_DENSITY * (w / px_per_m) * (h / px_per_m))


def _walkable(blocked: np.ndarray, pts: np.ndarray) -> np.ndarray:
    h, w = blocked.shape
    x = np.round(pts[:, 0]).astype(np.int64)
    y = np.round(pts[:, 1]).astype(np.int64)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    ok = np.zeros(len(pts), bool)
    ok[inside] = blocked[y[inside], x[inside]] == 0
    return ok


def _thin(pts: np.ndarray, min_dist: float) -> np.ndarray:
    """Indices of a subset with no two points closer than ``min_dist`` (greedy, in order)."""
    if len(pts) < 2:
        return np.arange(len(pts))
    keep = np.ones(len(pts), bool)
    for i, j in sorted(cKDTree(pts).query_pairs(min_dist)):
        if keep[i] and keep[j]:
            keep[j] = False
    return np.nonzero(keep)[0]


def sample_crowd(
    rng: np.random.Generator,
    blocked: np.ndarray,
    px_per_m: float,
    view_size: tuple[int, int],
    target_count: int,
    n_frames: int,
    focus: np.ndarray,
    head_diameter_m: float = 0.15,
) -> Crowd:
    """Place about ``target_count`` people per view: groups, queues, dense crowds, walkers.

    ``blocked`` (H, W) marks where nobody stands; ``focus`` (F, 2) holds the view centres in the
    world, around which dense crowds are put (a frame is a crop around where the people are).
    """
    if target_count <= 0:
        return Crowd.empty(n_frames)
    h, w = blocked.shape
    m = px_per_m
    view_area = view_size[0] * view_size[1]
    population = target_count * (w * h) / view_area
    positions, velocities, headings, moving = [], [], [], []

    def add(p, v, hd, mv):
        positions.append(np.atleast_2d(p))
        velocities.append(np.broadcast_to(v, (len(positions[-1]), 2)).copy())
        headings.append(np.broadcast_to(hd, (len(positions[-1]),)).copy())
        moving.append(np.broadcast_to(mv, (len(positions[-1]),)).copy())

    remaining = population
    if target_count >= 40 and rng.random() < 0.75:  # dense crowds around the camera path
        n_blobs = int(rng.integers(1, 3))
        share = rng.uniform(0.5, 0.85) * population / n_blobs
        for _ in range(n_blobs):
            density = rng.uniform(1.0, MAX_DENSITY) / m**2  # people per square pixel
            area = share / density
            aspect = rng.uniform(0.5, 2.0)
            ra, rb = math.sqrt(area / math.pi * aspect), math.sqrt(area / math.pi / aspect)
            centre = focus[rng.integers(len(focus))] + rng.normal(0, 0.25, 2) * np.array(view_size)
            spacing = math.sqrt(2.0 / (math.sqrt(3) * density))
            rot = rng.uniform(0, math.pi)
            nx, ny = int(ra / spacing) + 2, int(rb / (spacing * math.sqrt(3) / 2)) + 2
            gx, gy = np.meshgrid(np.arange(-nx, nx + 1), np.arange(-ny, ny + 1))
            lx = (gx + 0.5 * (gy % 2)) * spacing
            ly = gy * spacing * math.sqrt(3) / 2
            inside = (lx / ra) ** 2 + (ly / rb) ** 2 <= 1
            local = np.stack([lx[inside], ly[inside]], 1) + rng.normal(
                0, 0.15 * spacing, (int(inside.sum()), 2)
            )
            c, s = math.cos(rot), math.sin(rot)
            pts = centre + local @ np.array([[c, s], [-s, c]])
            facing = rng.uniform(0, 2 * math.pi)
            marching = rng.random() < 0.2
            v = (
                np.array([math.cos(facing), math.sin(facing)]) * rng.uniform(0.5, 1.0) * m
                if marching
                else np.zeros(2)
            )
            add(pts, v, facing + rng.normal(0, 0.6, len(pts)), marching)
            remaining -= len(pts)
    remaining = max(remaining, 0)
    n_queue_people = 0
    if remaining > 10 and rng.random() < 0.35:  # queues
        for _ in range(int(rng.integers(1, 3))):
            n = int(min(rng.integers(6, 40), remaining * 0.3))
            if n < 2:
                break
            start = np.array([rng.uniform(0, w), rng.uniform(0, h)])
            direction = rng.uniform(0, 2 * math.pi)
            bend = rng.normal(0, 0.08)
            pts, p, d = [], start.copy(), direction
            for _ in range(n):
                pts.append(p.copy())
                p = p + np.array([math.cos(d), math.sin(d)]) * rng.uniform(0.55, 0.9) * m
                d += bend
            pts = np.array(pts) + rng.normal(0, 0.08 * m, (n, 2))
            add(pts, np.zeros(2), direction + math.pi + rng.normal(0, 0.2, n), False)
            n_queue_people += n
    remaining = max(remaining - n_queue_people, 0)
    group_share = rng.uniform(0.2, 0.6)
    n_grouped = 0
    while n_grouped < remaining * group_share:  # groups of friends, standing or strolling together
        size = int(2 + rng.geometric(0.4) - 1)
        centre = np.array([rng.uniform(0, w), rng.uniform(0, h)])
        pts = centre + rng.normal(0, 0.35 * math.sqrt(size) * m, (size, 2))
        if rng.random() < 0.35:
            hd = rng.uniform(0, 2 * math.pi)
            v = np.array([math.cos(hd), math.sin(hd)]) * rng.uniform(0.8, 1.4) * m
            add(pts, v, hd + rng.normal(0, 0.15, size), True)
        else:
            to_centre = np.arctan2(centre[1] - pts[:, 1], centre[0] - pts[:, 0])
            add(pts, np.zeros(2), to_centre + rng.normal(0, 0.3, size), False)
        n_grouped += size
    n_single = rng.poisson(max(remaining - n_grouped, 0)) if remaining > n_grouped else 0
    if target_count < 5:
        n_single = max(n_single, rng.poisson(population))
    if n_single:  # scattered walkers and loiterers
        pts = np.stack([rng.uniform(0, w, n_single), rng.uniform(0, h, n_single)], 1)
        walking = rng.random(n_single) < 0.65
        hd = rng.uniform(0, 2 * math.pi, n_single)
        speed = np.clip(rng.normal(1.3, 0.25, n_single), 0.6, 2.2) * m * walking
        v = np.stack([np.cos(hd), np.sin(hd)], 1) * speed[:, None]
        positions.append(pts)
        velocities.append(v)
        headings.append(hd)
        moving.append(walking)
    if not positions:
        return Crowd.empty(n_frames)
    pos0 = np.concatenate(positions)
    vel, heading, mov = np.concatenate(velocities), np.concatenate(headings), np.concatenate(moving)
    keep = np.nonzero(_walkable(blocked, pos0))[0]
    keep = keep[_thin(pos0[keep], MIN_SPACING_M * m)]
    pos0, vel, heading, mov = pos0[keep], vel[keep], heading[keep], mov[keep]
    n = len(pos0)
    sway_sigma = np.where(mov, 0.08, 0.03) * m
    sway = rng.normal(0, 1, (n_frames, n, 2)) * sway_sigma[None, :, None]
    return Crowd(
        pos0=pos0,
        vel=vel,
        sway=sway,
        heading=heading,
        moving=mov,
        **sample_looks(rng, n, px_per_m, head_diameter_m),
    )


def sample_looks(
    rng: np.random.Generator, n: int, px_per_m: float, head_diameter_m: float = 0.15
) -> dict:
    """Body sizes and colours of ``n`` people (a per-sequence season shifts clothes darker)."""
    season = rng.uniform(0, 1)
    kind_p = np.array([0.3 + 0.35 * season, 0.25 - 0.1 * season, 0.45 - 0.25 * season])
    kind = rng.choice(3, size=n, p=kind_p / kind_p.sum())
    top = np.empty((n, 3))
    for k in range(3):
        choices = np.nonzero(_TOP_KIND == k)[0]
        sel = kind == k
        top[sel] = _TOPS[rng.choice(choices, size=int(sel.sum()))]
    top *= rng.uniform(0.8, 1.1, (n, 1)) * rng.uniform(0.93, 1.07, (n, 3))
    legs = _LEGS[rng.choice(len(_LEGS), size=n, p=[0.35, 0.25, 0.12, 0.1, 0.08 + 0.0, 0.1])]
    hair_kind = rng.choice(len(_HAIR) + 1, size=n, p=[0.33, 0.25, 0.1, 0.08, 0.07, 0.05, 0.12])
    hats = _TOPS[rng.integers(len(_TOPS), size=n)]
    hair = np.where(
        (hair_kind == len(_HAIR))[:, None], hats, _HAIR[np.minimum(hair_kind, len(_HAIR) - 1)]
    )
    hair = hair * rng.uniform(0.85, 1.15, (n, 1))
    scale = np.clip(rng.normal(1.0, 0.07, n), 0.8, 1.2)
    return {
        "shoulder": 0.45 * scale * px_per_m,
        "depth": 0.26 * scale * px_per_m,
        "head": head_diameter_m * np.clip(rng.normal(1.0, 0.05, n), 0.88, 1.12) * px_per_m,
        "height_m": 1.72 * scale,
        "top": np.clip(top, 0, 255),
        "legs": legs,
        "hair": np.clip(hair, 0, 255),
        "bag": rng.random(n) < 0.15,
        "phase": rng.uniform(0, 2 * math.pi, n),
    }


def head_positions(body: np.ndarray, heading: np.ndarray, offset_px: np.ndarray) -> np.ndarray:
    """Head centres (N, 2), ``offset_px`` ahead of the bodies, on the 1/16 px drawing grid."""
    forward = np.stack([np.cos(heading), np.sin(heading)], 1)
    return D.quantise(body + forward * np.asarray(offset_px)[:, None])


def draw_shadows(
    shadow: np.ndarray, body: np.ndarray, crowd: Crowd, index: np.ndarray, shadow_step: np.ndarray
) -> None:
    """Draw the shadows of people ``index`` (bodies ``body``, view pixels) into a uint8 mask.

    ``shadow_step`` is where the shadow of a point one metre up lands, relative to it (view pixels).
    """
    for k, i in enumerate(index):
        length = shadow_step * crowd.height_m[i]
        reach = float(np.hypot(*length))
        angle = math.atan2(length[1], length[0])
        D.ellipse(
            shadow,
            body[k] + 0.5 * length,
            (reach / 2 + crowd.depth[i] / 2, crowd.shoulder[i] * 0.38),
            angle,
            255,
        )
        D.circle(shadow, body[k] + length * 0.96, crowd.head[i] / 2, 255)


def draw_people(
    layer: np.ndarray,
    head_mask: np.ndarray | None,
    body: np.ndarray,
    heads: np.ndarray,
    heading: np.ndarray,
    crowd: Crowd,
    index: np.ndarray,
    t: int,
) -> None:
    """Draw people ``index`` of ``crowd``: legs and bags, then every body, then every head on top.

    ``body``, ``heads`` (M, 2) and ``heading`` (M,) are in view pixels / radians; ``head_mask``
    (uint8) receives the head discs when given.
    """
    fwd = np.stack([np.cos(heading), np.sin(heading)], 1)
    for k, i in enumerate(index):
        unit = crowd.shoulder[i] / 0.45
        if crowd.moving[i]:
            swing = math.sin(crowd.phase[i] + math.pi * t) * 0.22 * unit
            side = np.array([-fwd[k, 1], fwd[k, 0]]) * 0.09 * unit
            for sign in (1, -1):
                D.ellipse(
                    layer,
                    body[k] + fwd[k] * swing * sign + side * sign,
                    (0.11 * unit, 0.06 * unit),
                    heading[k],
                    D.colour_tuple(crowd.legs[i]),
                )
        if crowd.bag[i]:
            D.ellipse(
                layer,
                body[k] - fwd[k] * crowd.depth[i] * 0.55,
                (0.1 * unit, 0.16 * unit),
                heading[k],
                D.colour_tuple(crowd.legs[i] * 0.6),
            )
    for k, i in enumerate(index):
        D.ellipse(
            layer,
            body[k],
            (crowd.shoulder[i] / 2, crowd.depth[i] / 2),
            heading[k] + math.pi / 2,
            D.colour_tuple(crowd.top[i]),
        )
    for k, i in enumerate(index):
        D.circle(layer, heads[k], crowd.head[i] / 2, D.colour_tuple(crowd.hair[i]))
        if head_mask is not None:
            D.circle(head_mask, heads[k], crowd.head[i] / 2, 1, aa=False)
