"""Distractor families: person-sized things that are not people, scattered over a world.

None of them is ever labelled. They are placed on top of what the world's layout already holds
(its benches, bins, lamps, cars and trees), at rates per 100 m^2 scaled by
``SyntheticConfig.distractor_density``, on free ground (people are not placed on top of the
solid ones). Families:

- ``street``: bins, bollards, manhole covers, lamp posts, café chairs, dark specks, painted
  road markings;
- ``specks``: dark and bright specks (gum, litter, paper), head-sized blobs in hair colours
  (balls, dark stones), manhole covers;
- ``clutter``: shadows without their person, person-sized coloured shapes, bushes, chairs,
  dogs, head-like blobs, parked cars, bins;
- ``market`` (held out by default): crates, stall tables, traffic cones, parasols, balls,
  coloured shapes.

On top of a family, :data:`HARD_NEGATIVES` (used by the training stream,
``data.stream.hard_negatives``) scatters the person-sized things without a head that a trained
detector mistakes most often for people: square and round bins, coloured shapes, chairs, dogs,
head-sized blobs, bollards and manhole covers. It holds none of the held-out ``market`` family's
own objects (crates, tables, cones, parasols), so the held-out test split stays unseen.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic import objects
from dotloc.data.synthetic.canvas import WorldBuilder
from dotloc.data.synthetic.objects import pick_colour
from dotloc.data.synthetic.palettes import BRIGHT

_HAIRISH = [
    (20, 18, 18),
    (50, 35, 25),
    (95, 65, 40),
    (190, 160, 100),
    (150, 150, 150),
    (230, 230, 228),
]
# the people's saturated clothing colours, so no colour alone tells a person from a thing
_SATURATED = [*BRIGHT, (235, 235, 235), (30, 30, 34)]


def _pick(rng: np.random.Generator, pool) -> np.ndarray:
    """A colour of ``pool``, 0.85..1.1 times as bright."""
    return pick_colour(rng, pool) * rng.uniform(0.85, 1.1)


def manhole(b: WorldBuilder, p: np.ndarray) -> None:
    """A round (0.6..0.8 m) or square dark cover with a rim, flat on the ground."""
    rng = b.rng
    r = b.m(rng.uniform(0.3, 0.4))
    tone = rng.uniform(45, 95)
    square = rng.random() < 0.3
    angle = rng.uniform(0, math.pi)

    def draw(img):
        col = (tone, tone, tone * 1.02)
        if square:
            D.polygon(img, D.rectangle(p, 2 * r, 2 * r, angle), D.colour_tuple(col))
        else:
            D.circle(img, p, r, D.colour_tuple(np.array(col) * 0.8))
            D.circle(img, p, r * 0.85, D.colour_tuple(col))

    b.markings.append(draw)


def speck(b: WorldBuilder, p: np.ndarray, bright: bool = False) -> None:
    """A flat speck of 0.05..0.25 m: gum or a stain (dark), paper or a plastic lid (bright)."""
    rng = b.rng
    r = max(b.m(rng.uniform(0.03, 0.13)), 0.5)
    factor = rng.uniform(1.4, 2.2) if bright else rng.uniform(0.3, 0.7)
    aspect = rng.uniform(0.5, 1.0)
    angle = rng.uniform(0, math.pi)

    def draw(img):
        h, w = img.shape[:2]
        x, y = int(np.clip(p[0], 0, w - 1)), int(np.clip(p[1], 0, h - 1))
        col = np.clip(img[y, x].astype(np.float64) * factor + (40 if bright else 0), 0, 255)
        D.ellipse(img, p, (r, r * aspect), angle, D.colour_tuple(col))

    b.markings.append(draw)


def head_blob(b: WorldBuilder, p: np.ndarray) -> None:
    """A head-sized (0.12..0.3 m) blob in a hair colour with a small shadow: a ball, a stone."""
    rng = b.rng
    r = b.m(rng.uniform(0.06, 0.15))
    col = _pick(rng, _HAIRISH)
    b.cast_disc(p, r, r / b.ppm, pole_px=0)
    b.low.append(lambda img: D.circle(img, p, r, D.colour_tuple(col)))


def orphan_shadow(b: WorldBuilder, p: np.ndarray) -> None:
    """The shadow of a person who is outside the canvas, or of a statue: a shadow, no person."""
    rng = b.rng
    height = rng.uniform(1.5, 1.9)
    off = b.offset(height)
    reach = float(np.hypot(*off))
    angle = math.atan2(off[1], off[0])
    D.ellipse(b.shadow, p + 0.5 * off, (reach / 2 + b.m(0.13), b.m(0.17)), angle, 255)
    D.circle(b.shadow, p + 0.96 * off, b.m(0.08), 255)


def shape(b: WorldBuilder, p: np.ndarray) -> None:
    """A person-sized (0.2..0.6 m) shape in a saturated or neutral colour: a sign, a box, a mat."""
    rng = b.rng
    size = b.m(rng.uniform(0.2, 0.6))
    col = _pick(rng, _SATURATED)
    kind = int(rng.integers(3))
    angle = rng.uniform(0, math.pi)
    aspect = rng.uniform(0.4, 1.0)

    def draw(img):
        if kind == 0:
            D.ellipse(img, p, (size / 2, size / 2 * aspect), angle, D.colour_tuple(col))
        elif kind == 1:
            D.polygon(img, D.rectangle(p, size, size * aspect, angle), D.colour_tuple(col))
        else:
            tri = [
                p + size / 2 * np.array([math.cos(angle + a), math.sin(angle + a)])
                for a in (0, 2.1, 4.2)
            ]
            D.polygon(img, np.array(tri), D.colour_tuple(col))

    b.low.append(draw)
    if rng.random() < 0.5:
        b.cast_disc(p, size / 2, rng.uniform(0.2, 1.0), pole_px=0)


def chair(b: WorldBuilder, p: np.ndarray) -> None:
    """A café chair (0.45 m) seen from above: seat and backrest, four thin legs' shadow."""
    rng = b.rng
    s = b.m(rng.uniform(0.4, 0.5))
    angle = rng.uniform(0, 2 * math.pi)
    col = _pick(rng, [(30, 30, 32), (200, 200, 200), (150, 100, 60), (60, 90, 60), (170, 40, 40)])
    b.cast(D.rectangle(p, s, s, angle), 0.8)
    b.mark_blocked(centre=p, radius=s * 0.6)
    back = p - np.array([math.cos(angle), math.sin(angle)]) * s * 0.45

    def draw(img):
        D.polygon(img, D.rectangle(p, s, s, angle), D.colour_tuple(col))
        D.line(
            img,
            back - np.array([-math.sin(angle), math.cos(angle)]) * s / 2,
            back + np.array([-math.sin(angle), math.cos(angle)]) * s / 2,
            max(s * 0.15, 0.6),
            D.colour_tuple(col * 0.7),
        )

    b.low.append(draw)


def dog(b: WorldBuilder, p: np.ndarray) -> None:
    """A dog from above: a 0.5..0.9 m body ellipse with a small head at one end."""
    rng = b.rng
    length = b.m(rng.uniform(0.5, 0.9))
    angle = rng.uniform(0, 2 * math.pi)
    col = _pick(rng, _HAIRISH)
    d = np.array([math.cos(angle), math.sin(angle)])
    b.cast_disc(p, length * 0.25, 0.5, pole_px=0)

    def draw(img):
        D.ellipse(img, p, (length / 2, length * 0.18), angle, D.colour_tuple(col))
        D.circle(img, p + d * length * 0.55, length * 0.14, D.colour_tuple(col * 0.9))

    b.low.append(draw)


def marking(b: WorldBuilder, p: np.ndarray) -> None:
    """A painted road marking: a dash, an arrow head or a stop bar (white or yellow)."""
    rng = b.rng
    col = (230, 230, 225) if rng.random() < 0.7 else (225, 195, 60)
    angle = rng.uniform(0, math.pi)
    length, width = b.m(rng.uniform(0.5, 3.0)), max(b.m(rng.uniform(0.1, 0.3)), 0.8)
    d = np.array([math.cos(angle), math.sin(angle)])
    arrow = rng.random() < 0.3

    def draw(img):
        D.line(img, p - d * length / 2, p + d * length / 2, width, col)
        if arrow:
            n = np.array([-d[1], d[0]])
            tip = p + d * (length / 2 + b.m(0.6))
            D.polygon(
                img,
                np.array(
                    [tip, p + d * length / 2 + n * b.m(0.4), p + d * length / 2 - n * b.m(0.4)]
                ),
                col,
            )

    b.markings.append(draw)


def crate(b: WorldBuilder, p: np.ndarray) -> None:
    """A market crate (0.4..0.6 m) with produce-coloured contents."""
    rng = b.rng
    s = b.m(rng.uniform(0.4, 0.6))
    angle = rng.uniform(0, math.pi)
    wood = np.array([150, 115, 75]) * rng.uniform(0.7, 1.2)
    fill = _pick(rng, _SATURATED)
    b.cast(D.rectangle(p, s, s * 0.7, angle), 0.3)
    b.mark_blocked(centre=p, radius=s * 0.6)

    def draw(img):
        D.polygon(img, D.rectangle(p, s, s * 0.7, angle), D.colour_tuple(wood))
        D.polygon(img, D.rectangle(p, s * 0.8, s * 0.5, angle), D.colour_tuple(fill))

    b.low.append(draw)


def table(b: WorldBuilder, p: np.ndarray) -> None:
    """A stall or picnic table (1.2..2 m x 0.7 m)."""
    rng = b.rng
    length, width = b.m(rng.uniform(1.2, 2.0)), b.m(0.7)
    angle = rng.uniform(0, math.pi)
    col = _pick(rng, [(235, 235, 232), (150, 110, 70), (90, 90, 95), (40, 90, 150)])
    poly = D.rectangle(p, length, width, angle)
    b.cast(poly, 0.75)
    b.mark_blocked(poly)
    b.low.append(lambda img: D.polygon(img, poly, D.colour_tuple(col)))


def cone(b: WorldBuilder, p: np.ndarray) -> None:
    """A traffic cone from above: an orange disc with a white ring and a tip."""
    rng = b.rng
    r = b.m(rng.uniform(0.15, 0.22))
    b.cast_disc(p, r * 0.3, 0.7, pole_px=r)

    def draw(img):
        D.circle(img, p, r, (235, 110, 30))
        D.circle(img, p, r * 0.6, (235, 235, 230))
        D.circle(img, p, r * 0.3, (235, 110, 30))

    b.low.append(draw)


def parasol(b: WorldBuilder, p: np.ndarray) -> None:
    """A market parasol (2..3 m) on a pole: it hides the people under it (an occluder)."""
    rng = b.rng
    r = b.m(rng.uniform(1.0, 1.5))
    col = _pick(rng, _SATURATED)
    b.cast_disc(p, r, 2.3, pole_px=max(b.m(0.05), 0.6))
    D.circle(b.occluder, p, r * 0.95, 1, aa=False)
    b.mark_blocked(centre=p, radius=b.m(0.3))

    def draw(img):
        D.circle(img, p, r, D.colour_tuple(col))
        for j in range(4):
            a = j * math.pi / 4
            d = np.array([math.cos(a), math.sin(a)]) * r
            D.line(img, p - d, p + d, max(b.m(0.04), 0.5), D.colour_tuple(col * 0.8))

    b.tall.append(draw)


def _car(b: WorldBuilder, p: np.ndarray) -> None:
    objects.car(b, p, b.rng.uniform(0, math.pi))


PLACERS: dict[str, Callable[[WorldBuilder, np.ndarray], None]] = {
    "bin": objects.bin,
    "bollard": objects.bollard,
    "lamp": objects.lamp,
    "bush": objects.bush,
    "car": _car,
    "manhole": manhole,
    "speck_dark": speck,
    "speck_bright": lambda b, p: speck(b, p, bright=True),
    "head_blob": head_blob,
    "orphan_shadow": orphan_shadow,
    "shape": shape,
    "chair": chair,
    "dog": dog,
    "marking": marking,
    "crate": crate,
    "table": table,
    "cone": cone,
    "parasol": parasol,
}

#: per family: distractor kind -> how many per 100 m^2 at distractor_density 1
DISTRACTOR_SETS: dict[str, dict[str, float]] = {
    "street": {
        "bin": 0.6,
        "bollard": 1.2,
        "manhole": 0.6,
        "lamp": 0.4,
        "chair": 0.8,
        "speck_dark": 3.0,
        "marking": 0.6,
        "head_blob": 0.5,
    },
    "specks": {
        "speck_dark": 6.0,
        "speck_bright": 4.0,
        "head_blob": 2.0,
        "manhole": 0.5,
        "shape": 0.5,
    },
    "clutter": {
        "orphan_shadow": 1.2,
        "shape": 2.0,
        "bush": 0.4,
        "chair": 0.8,
        "dog": 0.4,
        "head_blob": 1.0,
        "car": 0.05,
        "bin": 0.4,
        "speck_bright": 1.0,
    },
    "market": {
        "crate": 2.0,
        "table": 0.5,
        "cone": 1.0,
        "parasol": 0.25,
        "head_blob": 1.0,
        "shape": 1.0,
        "speck_dark": 2.0,
    },
}


#: the hard negatives: kind -> how many per 100 m^2 at ``data.stream.hard_negatives`` 1
HARD_NEGATIVES: dict[str, float] = {
    "bin": 1.0,
    "shape": 2.0,
    "chair": 0.5,
    "dog": 0.3,
    "head_blob": 1.0,
    "bollard": 0.5,
    "manhole": 0.3,
}


def scatter_distractors(b: WorldBuilder, family: str, density: float = 1.0) -> dict[str, int]:
    """Place the distractors of ``family`` over the world; returns how many of each kind."""
    return scatter(b, DISTRACTOR_SETS[family], density)


def scatter(b: WorldBuilder, rates: dict[str, float], density: float = 1.0) -> dict[str, int]:
    """Place ``rates`` (kind -> how many per 100 m^2) x ``density`` things on free ground;
    returns how many of each kind were placed."""
    rng = b.rng
    placed = {}
    area = b.area_m2()
    for kind, rate in rates.items():
        n = int(rng.poisson(rate * density * area / 100.0))
        count = 0
        for _ in range(n):
            p = b.random_point()
            h, w = b.blocked.shape
            x, y = int(np.clip(p[0], 0, w - 1)), int(np.clip(p[1], 0, h - 1))
            if b.blocked[y, x] or b.occluder[y, x]:
                continue
            PLACERS[kind](b, p)
            count += 1
        placed[kind] = count
    return placed
