"""Object placers: the things a layout puts on its world (trees, buildings, cars, street furniture).

Each placer draws one object through a :class:`.canvas.WorldBuilder` from the builder's random
generator: its cast shadow (lengths from its height and the sun's elevation), its ``occluder`` /
``blocked`` marks and its deferred drawing (``low`` or ``tall`` layer). Placers marked
:func:`solid` do nothing in a flat world; :func:`spots` (flat marks) draws in every world.
Distractors are sized like people and heads on purpose: bollards and lamp heads are head-sized
dark discs with a long shadow, bins and bushes are body-sized, spots are head-sized dark marks.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from typing import Concatenate, ParamSpec

import numpy as np

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic.canvas import WorldBuilder

P = ParamSpec("P")

#: colour pools (RGB) of roofs, cars and litter bins
ROOF_COLOURS = (
    (150, 70, 55),
    (120, 120, 125),
    (90, 90, 95),
    (170, 165, 155),
    (110, 75, 60),
    (70, 80, 90),
)
CAR_COLOURS = (
    (220, 220, 222),
    (25, 25, 28),
    (120, 122, 128),
    (160, 30, 30),
    (30, 50, 120),
    (180, 180, 185),
    (60, 70, 60),
)
BIN_COLOURS = ((30, 60, 40), (30, 30, 32), (110, 110, 115), (40, 60, 120), (200, 120, 30))


def pick_colour(rng: np.random.Generator, pool: Sequence[Sequence[float]]) -> np.ndarray:
    """One colour of ``pool``, uniformly (one draw of ``rng``), as a float64 RGB array."""
    return np.array(pool[int(rng.integers(len(pool)))], np.float64)


def solid(
    place: Callable[Concatenate[WorldBuilder, P], None],
) -> Callable[Concatenate[WorldBuilder, P], None]:
    """Make an object placer do nothing in a flat world (ground, markings and spots only)."""

    @functools.wraps(place)
    def placer(b: WorldBuilder, *args: P.args, **kwargs: P.kwargs) -> None:
        if not b.flat:
            place(b, *args, **kwargs)

    return placer


@solid
def tree(b: WorldBuilder, centre) -> None:
    """A tree (crown 1.5..4.5 m, 5..14 m tall): leaf clumps lit from the sun's side, an occluder."""
    rng = b.rng
    r = b.m(rng.uniform(1.5, 4.5))
    height = rng.uniform(5, 14)
    trunk = max(b.m(rng.uniform(0.2, 0.4)), 0.8)
    b.cast_disc(centre, r * rng.uniform(0.9, 1.1), height * 0.7, pole_px=0)
    D.line(b.shadow, centre, np.asarray(centre) + b.offset(height * 0.45), trunk, 255)
    D.circle(b.occluder, centre, r * 0.92, 1, aa=False)
    b.mark_blocked(centre=centre, radius=r)
    green = np.array([rng.uniform(30, 70), rng.uniform(70, 115), rng.uniform(25, 55)])
    if rng.random() < 0.15:  # autumn or copper foliage
        green = np.array([rng.uniform(110, 160), rng.uniform(80, 110), rng.uniform(30, 50)])
    n_clumps = int(rng.integers(12, 30))
    offsets = rng.normal(0, 0.45, size=(n_clumps, 2)) * r
    radii = r * rng.uniform(0.25, 0.5, size=n_clumps)
    sun = -b.shadow_dir
    lit = np.clip((offsets @ sun) / r, -1, 1)
    tones = rng.uniform(0.8, 1.1, size=n_clumps) + 0.25 * lit

    def draw(img: np.ndarray) -> None:
        D.circle(img, centre, r, D.colour_tuple(green * 0.6))
        for k in np.argsort(lit):
            c = np.asarray(centre) + np.clip(offsets[k], -0.7 * r, 0.7 * r)
            D.circle(img, c, radii[k], D.colour_tuple(green * tones[k]))

    b.tall.append(draw)


@solid
def building(b: WorldBuilder, centre, length: float, width: float, angle: float) -> None:
    """A building ``length`` x ``width`` px at ``angle``: flat roof with units, or pitched."""
    rng = b.rng
    poly = D.rectangle(centre, length, width, angle)
    b.cast(poly, rng.uniform(4, 20))
    D.polygon(b.occluder, poly, 1, aa=False)
    b.mark_blocked(poly)
    base = pick_colour(rng, ROOF_COLOURS) * rng.uniform(0.8, 1.15)
    pitched = rng.random() < 0.5
    c, s = math.cos(angle), math.sin(angle)
    normal = np.array([-s, c])
    lit = float(-b.shadow_dir @ normal)
    units = [
        (rng.uniform(-0.4, 0.4) * length, rng.uniform(-0.35, 0.35) * width)
        for _ in range(rng.integers(0, 5))
    ]

    def draw(img: np.ndarray) -> None:
        if pitched:
            half_a = D.rectangle(np.asarray(centre) + normal * width / 4, length, width / 2, angle)
            half_b = D.rectangle(np.asarray(centre) - normal * width / 4, length, width / 2, angle)
            D.polygon(img, half_a, D.colour_tuple(base * (1.0 + 0.2 * lit)))
            D.polygon(img, half_b, D.colour_tuple(base * (1.0 - 0.2 * lit)))
            D.line(
                img,
                np.asarray(centre) - np.array([c, s]) * length / 2,
                np.asarray(centre) + np.array([c, s]) * length / 2,
                max(b.m(0.15), 1),
                D.colour_tuple(base * 0.7),
            )
        else:
            D.polygon(img, poly, D.colour_tuple(base))
            D.polygon(
                img,
                D.rectangle(centre, length - b.m(0.6), width - b.m(0.6), angle),
                D.colour_tuple(base * 0.9),
            )
            for du, dv in units:  # air-conditioning units, skylights
                p = np.asarray(centre) + np.array([c, s]) * du + normal * dv
                D.polygon(
                    img,
                    D.rectangle(p, b.m(1.2), b.m(0.8), angle),
                    D.colour_tuple((190, 190, 188)),
                )

    b.tall.append(draw)


@solid
def car(b: WorldBuilder, centre, angle: float) -> None:
    """A car (3.9..4.9 m) with windscreen, rear window and roof, its long axis at ``angle``."""
    rng = b.rng
    length, width = b.m(rng.uniform(3.9, 4.9)), b.m(rng.uniform(1.7, 1.95))
    poly = D.rectangle(centre, length, width, angle)
    b.cast(poly, 1.45)
    b.mark_blocked(poly)
    body = pick_colour(rng, CAR_COLOURS)
    d = np.array([math.cos(angle), math.sin(angle)])

    def draw(img: np.ndarray) -> None:
        D.polygon(img, poly, D.colour_tuple(body))
        D.polygon(
            img,
            D.rectangle(np.asarray(centre) + d * length * 0.12, length * 0.22, width * 0.8, angle),
            (30, 35, 40),
        )
        D.polygon(
            img,
            D.rectangle(np.asarray(centre) - d * length * 0.3, length * 0.12, width * 0.75, angle),
            (35, 38, 44),
        )
        D.polygon(
            img,
            D.rectangle(np.asarray(centre) - d * length * 0.08, length * 0.32, width * 0.78, angle),
            D.colour_tuple(body * 0.92),
        )

    b.low.append(draw)


@solid
def bollard(b: WorldBuilder, centre) -> None:
    """A bollard: a head-sized (0.16..0.3 m) disc with a long thin shadow."""
    r = b.m(b.rng.uniform(0.08, 0.15))
    b.cast_disc(centre, r, b.rng.uniform(0.6, 1.1))
    b.mark_blocked(centre=centre, radius=r * 1.5)
    tone = b.rng.choice([40.0, 70.0, 150.0, 190.0])
    b.low.append(lambda img: D.circle(img, centre, r, D.colour_tuple((tone, tone, tone * 1.05))))


@solid
def lamp(b: WorldBuilder, centre) -> None:
    """A lamp post (3.5..8 m) with an arm and a head-sized lamp head."""
    rng = b.rng
    height = rng.uniform(3.5, 8.0)
    arm_angle = rng.uniform(0, 2 * math.pi)
    arm = np.array([math.cos(arm_angle), math.sin(arm_angle)]) * b.m(rng.uniform(0.0, 1.2))
    head_r = b.m(rng.uniform(0.12, 0.3))
    off = b.offset(height)
    D.line(b.shadow, centre, np.asarray(centre) + off, max(b.m(0.12), 0.8), 255)
    D.circle(b.shadow, np.asarray(centre) + off + arm, head_r, 255)
    b.mark_blocked(centre=centre, radius=b.m(0.25))
    tone = rng.choice([35.0, 60.0, 200.0])

    def draw(img: np.ndarray) -> None:
        D.line(
            img,
            centre,
            np.asarray(centre) + arm,
            max(b.m(0.06), 0.7),
            D.colour_tuple((tone,) * 3),
        )
        D.circle(img, np.asarray(centre) + arm, head_r, D.colour_tuple((tone, tone, tone)))

    b.low.append(draw)


@solid
def bin(b: WorldBuilder, centre) -> None:
    """A litter bin, round or square (0.45..0.7 m), body-sized."""
    rng = b.rng
    r = b.m(rng.uniform(0.22, 0.35))
    b.cast_disc(centre, r, 1.0)
    b.mark_blocked(centre=centre, radius=r * 1.3)
    col = pick_colour(rng, BIN_COLOURS)
    square = rng.random() < 0.4
    angle = rng.uniform(0, math.pi)

    def draw(img: np.ndarray) -> None:
        if square:
            D.polygon(img, D.rectangle(centre, 2 * r, 2 * r, angle), D.colour_tuple(col))
        else:
            D.circle(img, centre, r, D.colour_tuple(col))
            D.circle(img, centre, r * 0.6, D.colour_tuple(col * 0.6))

    b.low.append(draw)


@solid
def bench(b: WorldBuilder, centre, angle: float) -> None:
    """A wooden bench (1.5..2.2 m x 0.55 m) with slats, along ``angle``."""
    length, width = b.m(b.rng.uniform(1.5, 2.2)), b.m(0.55)
    poly = D.rectangle(centre, length, width, angle)
    b.cast(poly, 0.45)
    b.mark_blocked(poly)
    wood = np.array([130, 95, 60]) * b.rng.uniform(0.7, 1.2)
    normal = np.array([-math.sin(angle), math.cos(angle)])

    def draw(img: np.ndarray) -> None:
        D.polygon(img, poly, D.colour_tuple(wood))
        for k in (-1, 0, 1):
            p = np.asarray(centre) + normal * k * width * 0.3
            D.line(
                img,
                p - np.array([math.cos(angle), math.sin(angle)]) * length / 2,
                p + np.array([math.cos(angle), math.sin(angle)]) * length / 2,
                max(width * 0.06, 0.6),
                D.colour_tuple(wood * 0.6),
            )

    b.low.append(draw)


@solid
def bush(b: WorldBuilder, centre) -> None:
    """A bush of one to five discs (0.3..1 m), lit from the sun's side."""
    rng = b.rng
    parts = [
        (
            np.asarray(centre) + rng.normal(0, 0.5, 2) * b.m(0.6),
            b.m(rng.uniform(0.3, 1.0)),
        )
        for _ in range(rng.integers(1, 6))
    ]
    for c, r in parts:
        b.cast_disc(c, r, 0.6)
        b.mark_blocked(centre=c, radius=r)
    green = np.array([rng.uniform(30, 60), rng.uniform(60, 100), rng.uniform(20, 45)])

    def draw(img: np.ndarray) -> None:
        for c, r in parts:
            D.circle(img, c, r, D.colour_tuple(green * 0.7))
            D.circle(
                img,
                np.asarray(c) - b.shadow_dir * r * 0.25,
                r * 0.7,
                D.colour_tuple(green * 1.1),
            )

    b.low.append(draw)


def spots(b: WorldBuilder, region: np.ndarray, n: int) -> None:
    """Gum spots, stains, manhole covers and drains: flat dark marks of head size."""
    rng = b.rng
    w, h = b.size
    pts = np.stack([rng.uniform(0, w, n), rng.uniform(0, h, n)], 1)
    inside = (
        region[np.clip(pts[:, 1].astype(int), 0, h - 1), np.clip(pts[:, 0].astype(int), 0, w - 1)]
        > 0
    )
    pts = pts[inside]
    radii = b.m(rng.choice([0.03, 0.06, 0.1, 0.3], size=len(pts), p=[0.55, 0.3, 0.13, 0.02]))
    tones = rng.uniform(0.45, 0.85, size=len(pts))

    def draw(img: np.ndarray) -> None:
        for p, r, t in zip(pts, radii, tones):
            x, y = int(np.clip(p[0], 0, w - 1)), int(np.clip(p[1], 0, h - 1))
            D.circle(img, p, max(r, 0.5), D.colour_tuple(img[y, x].astype(np.float64) * t))

    b.markings.append(draw)
