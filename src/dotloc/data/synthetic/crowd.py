"""People: who stands, walks, sits or lies where (groups, queues, dense crowds, walkers).

How a person looks comes from two per-sequence style families: the palette
(:mod:`.palettes`: clothes, hair, hats, umbrellas) and the person model (:mod:`.people`: drawing
primitives, proportions, poses, accessories). Shadows fall in the sequence's sun direction with
lengths from the person's height (by pose) and the sun's elevation. Heads are drawn after every
body and shadow, so every labelled head is visible unless its own umbrella covers it; the label is
the head disc's centre, on the same 1/16-pixel grid that OpenCV draws it on.

Positions live in world pixels at frame 0 and move with a per-person velocity (pixels per frame,
one frame per second) plus a small per-frame sway. People are placed at least ``MIN_SPACING_M``
apart at frame 0 and then walk on without avoiding each other, so a walker's head can pass within
a pixel of another head (4 of the quickstart set's 372 frames hold such a pair). Both stay
labelled: the labels are where the generator drew heads, and the label check
(:func:`dotloc.data.labels.warn_duplicates`) expects this of generated sets.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic.crowd_record import LIE, SIT, STAND, Crowd
from dotloc.data.synthetic.palettes import PALETTES, sample_colours
from dotloc.data.synthetic.people import PERSON_MODELS, draw_people, draw_shadows

MAX_DENSITY = 2.5  # people per square metre that a view is allowed to hold
MIN_SPACING_M = 0.3  # closest two people's centres may come when placed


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
    palette: str = "everyday",
    person: str = "ellipse",
) -> Crowd:
    """Place about ``target_count`` people per view: groups, queues, dense crowds, walkers.

    ``blocked`` (H, W) marks where nobody stands; ``focus`` (F, 2) holds the view centres in the
    world, around which dense crowds are put (a frame is a crop around where the people are).
    ``palette`` and ``person`` name the style families of their looks. Some of the people who
    stand still sit or lie (by the person model's pose mix).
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
    if target_count >= 30 and rng.random() < 0.75:  # dense crowds around the camera path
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
        spread = 0.22 if rng.random() < 0.4 else 0.35  # some groups stand shoulder to shoulder
        pts = centre + rng.normal(0, spread * math.sqrt(size) * m, (size, 2))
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
    looks = sample_looks(rng, n, px_per_m, head_diameter_m, palette, person)
    model = PERSON_MODELS[person]
    u = rng.random(n)
    pose = np.where(~mov & (u < model.sit_p), SIT, STAND)
    pose = np.where(~mov & (u >= model.sit_p) & (u < model.sit_p + model.lie_p), LIE, pose)
    looks["pose"] = pose.astype(np.int64)
    looks["has_stroller"] = looks["has_stroller"] & (pose == STAND)
    looks["umbrella"][pose == LIE] = np.nan
    return Crowd(pos0=pos0, vel=vel, sway=sway, heading=heading, moving=mov, **looks)


def sample_looks(
    rng: np.random.Generator,
    n: int,
    px_per_m: float,
    head_diameter_m: float = 0.15,
    palette: str = "everyday",
    person: str = "ellipse",
) -> dict:
    """Body sizes, colours and accessories of ``n`` standing people (keyword args of ``Crowd``).

    ``palette`` and ``person`` name the families (:data:`.palettes.PALETTES`,
    :data:`.people.PERSON_MODELS`).
    """
    model = PERSON_MODELS[person]
    colours = sample_colours(rng, PALETTES[palette], n)
    scale = np.clip(rng.normal(1.0, 0.07, n), 0.8, 1.2)
    child = rng.random(n) < 0.06  # children: smaller bodies, relatively larger heads
    scale = np.where(child, rng.uniform(0.6, 0.78, n), scale)
    depth_ratio = rng.uniform(*model.depth_ratio, n)
    head_scale = rng.uniform(*model.head_scale, n)
    shoulder_m = model.shoulder_m * scale
    return {
        "shoulder": shoulder_m * px_per_m,
        "depth": shoulder_m * depth_ratio * px_per_m,
        "head": head_diameter_m
        * head_scale
        * np.clip(rng.normal(1.0, 0.04, n), 0.9, 1.1)
        * px_per_m,
        "height_m": 1.72 * scale,
        "top": colours["top"],
        "legs": colours["legs"],
        "hair": colours["hair"],
        "bag": rng.random(n) < model.bag_p,
        "phase": rng.uniform(0, 2 * math.pi, n),
        "skin": colours["skin"],
        "arm_colour": colours["arms"],
        "brim": colours["brim"],
        "umbrella": colours["umbrella"],
        "accessory": np.clip(
            np.where(
                (rng.random(n) < 0.5)[:, None],
                colours["legs"] * 0.7,
                rng.uniform(20, 230, (n, 3)),
            ),
            0,
            255,
        ),
        "arms": rng.random(n) < model.arms_p,
        "backpack": rng.random(n) < model.backpack_p,
        "has_stroller": rng.random(n) < model.stroller_p,
        "pose": np.full(n, STAND, np.int64),
        "model": person,
    }


def head_positions(body: np.ndarray, heading: np.ndarray, offset_px: np.ndarray) -> np.ndarray:
    """Head centres (N, 2), ``offset_px`` ahead of the bodies, on the 1/16 px drawing grid."""
    forward = np.stack([np.cos(heading), np.sin(heading)], 1)
    return D.quantise(body + forward * np.asarray(offset_px)[:, None])


__all__ = [
    "Crowd",
    "draw_people",
    "draw_shadows",
    "head_positions",
    "sample_crowd",
    "sample_looks",
    "view_capacity",
]
