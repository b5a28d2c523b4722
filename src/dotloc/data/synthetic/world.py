"""The static world a sequence is filmed over: ground, markings, objects, shadows, occluders.

A world is a canvas larger than the view (the camera drifts over it). It is one of four kinds:

- ``park``: lawn crossed by gravel/paved paths, trees, bushes, benches, bins, lamps;
- ``plaza``: paving, flower/grass beds with trees, bollard rows, benches, bins, lamps, buildings;
- ``street``: an asphalt road with lane lines and a zebra crossing, kerbs, parked cars,
  pavements with trees, lamps, bollards and buildings alongside;
- ``parking``: an asphalt lot with bay lines, cars, grass islands with trees, lamps.

The surfaces' textures come from the sequence's ground family (:data:`.textures.GROUND_FAMILIES`)
and the light from its lighting family (:data:`LIGHTING`); its distractor family scatters
extra non-people (:mod:`.distractors`). Shadows fall in one per-sequence sun direction, with
lengths from object heights and the sun's elevation, and softness from the lighting. Distractors have people's and heads' sizes on purpose: bollards and lamp heads are
head-sized dark discs with a long shadow, bins and bushes are body-sized, gum spots and
manhole covers are head-sized dark marks on the ground.

Masks: ``occluder`` marks tall things that hide people walking under them (tree canopies, roofs);
``blocked`` marks where people are not placed (occluders plus cars, bins, benches, bushes...).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic.distractors import scatter_distractors
from dotloc.data.synthetic.textures import GROUND_FAMILIES, GROUND_TEXTURES

KINDS = ("park", "plaza", "street", "parking")


@dataclass(frozen=True)
class Lighting:
    """A lighting family: ranges of sun elevation (deg), shadow strength and softness (m), tint."""

    elevation_deg: tuple[float, float]
    strength: tuple[float, float]
    softness_m: tuple[float, float]
    tint: tuple[float, float, float]  # multiplies the frame's white balance (light colour)


#: lighting families: high sun, low sun (long shadows, warm), overcast (faint soft shadows),
#: hazy (held out by default: medium, soft shadows, cool light)
LIGHTING: dict[str, Lighting] = {
    "midday": Lighting((45, 75), (0.35, 0.6), (0.02, 0.05), (1.0, 1.0, 1.0)),
    "low_sun": Lighting((10, 28), (0.4, 0.65), (0.03, 0.08), (1.08, 1.0, 0.86)),
    "overcast": Lighting((30, 70), (0.05, 0.2), (0.15, 0.4), (0.97, 1.0, 1.04)),
    "hazy": Lighting((22, 45), (0.2, 0.35), (0.08, 0.16), (0.95, 1.0, 1.08)),
}


@dataclass
class World:
    """A world canvas with its masks and lighting (see the module docstring)."""

    image: np.ndarray  # (H, W, 3) uint8 RGB
    occluder: np.ndarray  # (H, W) uint8, 1 where people are hidden
    blocked: np.ndarray  # (H, W) uint8, 1 where people are not placed
    shadow_dir: np.ndarray  # (2,) unit vector, the direction shadows fall (world pixels)
    sun_elevation: float  # radians
    shadow_strength: float  # 0..1, how much a full shadow darkens
    px_per_m: float
    kind: str
    shadow_softness_m: float = 0.04  # blur (sigma, metres) of shadow edges
    light_tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    distractors: dict | None = None  # kind -> how many were scattered
    shade: np.ndarray | None = None  # (H, W) uint8 soft cast-shadow mask (255 = full shadow)

    @property
    def size(self) -> tuple[int, int]:
        """Canvas size (width, height)."""
        return self.image.shape[1], self.image.shape[0]

    def shadow_offset(self, height_m: float) -> np.ndarray:
        """Where the shadow of a point ``height_m`` up lands, relative to it (pixels)."""
        return self.shadow_dir * (height_m / math.tan(self.sun_elevation)) * self.px_per_m


def _object(method):
    """An object placer that does nothing in a flat world (ground, markings and spots only)."""

    def place(self, *args, **kwargs):
        if not self.flat:
            method(self, *args, **kwargs)

    place.__doc__ = method.__doc__
    return place


class _Builder:
    """Accumulates ground, shadow polygons and object drawing for one world."""

    def __init__(
        self,
        rng: np.random.Generator,
        size: tuple[int, int],
        px_per_m: float,
        kind: str,
        flat: bool = False,
        ground: str = "temperate",
        lighting: str = "midday",
    ):
        self.rng, self.size, self.ppm, self.kind, self.flat = rng, size, px_per_m, kind, flat
        self.textures = GROUND_FAMILIES[ground]
        self.placed: dict[str, int] = {}
        w, h = size
        self.ground = np.zeros((h, w, 3), np.float32)
        self.shadow = np.zeros((h, w), np.uint8)
        self.occluder = np.zeros((h, w), np.uint8)
        self.blocked = np.zeros((h, w), np.uint8)
        self.markings: list[Callable[[np.ndarray], None]] = []
        self.low: list[Callable[[np.ndarray], None]] = []
        self.tall: list[Callable[[np.ndarray], None]] = []
        az = rng.uniform(0, 2 * math.pi)
        self.shadow_dir = np.array([math.cos(az), math.sin(az)])
        light = LIGHTING[lighting]
        self.sun_elevation = math.radians(rng.uniform(*light.elevation_deg))
        self.shadow_strength = rng.uniform(*light.strength)
        self.shadow_softness_m = rng.uniform(*light.softness_m)
        self.light_tint = light.tint

    # geometry helpers ---------------------------------------------------------------------
    def m(self, metres: float) -> float:
        return metres * self.ppm

    def area_m2(self) -> float:
        w, h = self.size
        return w * h / self.ppm**2

    def random_point(self, margin: float = 0.0) -> np.ndarray:
        w, h = self.size
        return np.array(
            [self.rng.uniform(-margin, w + margin), self.rng.uniform(-margin, h + margin)]
        )

    def offset(self, height_m: float) -> np.ndarray:
        return self.shadow_dir * (height_m / math.tan(self.sun_elevation)) * self.ppm

    def cast(self, footprint: np.ndarray, height_m: float) -> None:
        """Shadow of a prism ``height_m`` tall on ``footprint`` (N, 2): hull of base and top."""
        pts = np.concatenate([footprint, footprint + self.offset(height_m)]).astype(np.float32)
        hull = cv2.convexHull(pts).reshape(-1, 2)
        D.polygon(self.shadow, hull, 255)

    def cast_disc(
        self, centre, radius: float, height_m: float, pole_px: float | None = None
    ) -> None:
        """Shadow of a disc ``height_m`` up on a pole ``pole_px`` wide (tree, lamp, bollard)."""
        off = self.offset(height_m)
        pole = max(radius * 0.5, 0.8) if pole_px is None else pole_px
        if pole > 0:
            D.line(self.shadow, centre, np.asarray(centre) + off, pole, 255)
        D.circle(self.shadow, np.asarray(centre) + off, radius, 255)

    def mark_blocked(
        self, poly: np.ndarray | None = None, centre=None, radius: float = 0.0
    ) -> None:
        if poly is not None:
            D.polygon(self.blocked, poly, 1, aa=False)
        if centre is not None:
            D.circle(self.blocked, centre, radius, 1, aa=False)

    def paint(self, mask: np.ndarray, role: str) -> None:
        """Lay a texture of ``role`` where ``mask`` (H, W uint8) is set, softened at the edge.

        ``role`` is grass, paving, asphalt or gravel; the ground family picks the texture.
        """
        ys, xs = np.nonzero(mask)
        if len(xs) == 0:
            return
        options = self.textures[role]
        texture = options[int(self.rng.integers(len(options)))]
        x0, x1 = max(xs.min() - 2, 0), min(xs.max() + 3, self.size[0])
        y0, y1 = max(ys.min() - 2, 0), min(ys.max() + 3, self.size[1])
        tex = GROUND_TEXTURES[texture](self.rng, (x1 - x0, y1 - y0), self.ppm)
        if (x0, y0, x1, y1) == (0, 0, *self.size) and mask.all():
            self.ground[:] = tex
            return
        soft = cv2.GaussianBlur(mask[y0:y1, x0:x1].astype(np.float32), (0, 0), 0.7)[..., None]
        region = self.ground[y0:y1, x0:x1]
        region[:] = region * (1 - soft) + tex * soft

    def full_mask(self) -> np.ndarray:
        return np.ones(self.size[::-1], np.uint8)

    # objects -------------------------------------------------------------------------------
    @_object
    def tree(self, centre) -> None:
        rng = self.rng
        r = self.m(rng.uniform(1.5, 4.5))
        height = rng.uniform(5, 14)
        trunk = max(self.m(rng.uniform(0.2, 0.4)), 0.8)
        self.cast_disc(centre, r * rng.uniform(0.9, 1.1), height * 0.7, pole_px=0)
        D.line(self.shadow, centre, np.asarray(centre) + self.offset(height * 0.45), trunk, 255)
        D.circle(self.occluder, centre, r * 0.92, 1, aa=False)
        self.mark_blocked(centre=centre, radius=r)
        green = np.array([rng.uniform(30, 70), rng.uniform(70, 115), rng.uniform(25, 55)])
        if rng.random() < 0.15:  # autumn or copper foliage
            green = np.array([rng.uniform(110, 160), rng.uniform(80, 110), rng.uniform(30, 50)])
        n_clumps = int(rng.integers(12, 30))
        offsets = rng.normal(0, 0.45, size=(n_clumps, 2)) * r
        radii = r * rng.uniform(0.25, 0.5, size=n_clumps)
        sun = -self.shadow_dir
        lit = np.clip((offsets @ sun) / r, -1, 1)
        tones = rng.uniform(0.8, 1.1, size=n_clumps) + 0.25 * lit

        def draw(img: np.ndarray) -> None:
            D.circle(img, centre, r, D.colour_tuple(green * 0.6))
            for k in np.argsort(lit):
                c = np.asarray(centre) + np.clip(offsets[k], -0.7 * r, 0.7 * r)
                D.circle(img, c, radii[k], D.colour_tuple(green * tones[k]))

        self.tall.append(draw)

    @_object
    def building(self, centre, length: float, width: float, angle: float) -> None:
        rng = self.rng
        poly = D.rectangle(centre, length, width, angle)
        self.cast(poly, rng.uniform(4, 20))
        D.polygon(self.occluder, poly, 1, aa=False)
        self.mark_blocked(poly)
        palette = [
            (150, 70, 55),
            (120, 120, 125),
            (90, 90, 95),
            (170, 165, 155),
            (110, 75, 60),
            (70, 80, 90),
        ]
        base = np.array(palette[rng.integers(len(palette))], np.float64) * rng.uniform(0.8, 1.15)
        pitched = rng.random() < 0.5
        c, s = math.cos(angle), math.sin(angle)
        normal = np.array([-s, c])
        lit = float(-self.shadow_dir @ normal)
        units = [
            (rng.uniform(-0.4, 0.4) * length, rng.uniform(-0.35, 0.35) * width)
            for _ in range(rng.integers(0, 5))
        ]

        def draw(img: np.ndarray) -> None:
            if pitched:
                half_a = D.rectangle(
                    np.asarray(centre) + normal * width / 4, length, width / 2, angle
                )
                half_b = D.rectangle(
                    np.asarray(centre) - normal * width / 4, length, width / 2, angle
                )
                D.polygon(img, half_a, D.colour_tuple(base * (1.0 + 0.2 * lit)))
                D.polygon(img, half_b, D.colour_tuple(base * (1.0 - 0.2 * lit)))
                D.line(
                    img,
                    np.asarray(centre) - np.array([c, s]) * length / 2,
                    np.asarray(centre) + np.array([c, s]) * length / 2,
                    max(self.m(0.15), 1),
                    D.colour_tuple(base * 0.7),
                )
            else:
                D.polygon(img, poly, D.colour_tuple(base))
                D.polygon(
                    img,
                    D.rectangle(centre, length - self.m(0.6), width - self.m(0.6), angle),
                    D.colour_tuple(base * 0.9),
                )
                for du, dv in units:  # air-conditioning units, skylights
                    p = np.asarray(centre) + np.array([c, s]) * du + normal * dv
                    D.polygon(
                        img,
                        D.rectangle(p, self.m(1.2), self.m(0.8), angle),
                        D.colour_tuple((190, 190, 188)),
                    )

        self.tall.append(draw)

    @_object
    def car(self, centre, angle: float) -> None:
        rng = self.rng
        length, width = self.m(rng.uniform(3.9, 4.9)), self.m(rng.uniform(1.7, 1.95))
        poly = D.rectangle(centre, length, width, angle)
        self.cast(poly, 1.45)
        self.mark_blocked(poly)
        palette = [
            (220, 220, 222),
            (25, 25, 28),
            (120, 122, 128),
            (160, 30, 30),
            (30, 50, 120),
            (180, 180, 185),
            (60, 70, 60),
        ]
        body = np.array(palette[rng.integers(len(palette))], np.float64)
        d = np.array([math.cos(angle), math.sin(angle)])

        def draw(img: np.ndarray) -> None:
            D.polygon(img, poly, D.colour_tuple(body))
            D.polygon(
                img,
                D.rectangle(
                    np.asarray(centre) + d * length * 0.12, length * 0.22, width * 0.8, angle
                ),
                (30, 35, 40),
            )
            D.polygon(
                img,
                D.rectangle(
                    np.asarray(centre) - d * length * 0.3, length * 0.12, width * 0.75, angle
                ),
                (35, 38, 44),
            )
            D.polygon(
                img,
                D.rectangle(
                    np.asarray(centre) - d * length * 0.08, length * 0.32, width * 0.78, angle
                ),
                D.colour_tuple(body * 0.92),
            )

        self.low.append(draw)

    @_object
    def bollard(self, centre) -> None:
        r = self.m(self.rng.uniform(0.08, 0.15))
        self.cast_disc(centre, r, self.rng.uniform(0.6, 1.1))
        self.mark_blocked(centre=centre, radius=r * 1.5)
        tone = self.rng.choice([40.0, 70.0, 150.0, 190.0])
        self.low.append(
            lambda img: D.circle(img, centre, r, D.colour_tuple((tone, tone, tone * 1.05)))
        )

    @_object
    def lamp(self, centre) -> None:
        rng = self.rng
        height = rng.uniform(3.5, 8.0)
        arm_angle = rng.uniform(0, 2 * math.pi)
        arm = np.array([math.cos(arm_angle), math.sin(arm_angle)]) * self.m(rng.uniform(0.0, 1.2))
        head_r = self.m(rng.uniform(0.12, 0.3))
        off = self.offset(height)
        D.line(self.shadow, centre, np.asarray(centre) + off, max(self.m(0.12), 0.8), 255)
        D.circle(self.shadow, np.asarray(centre) + off + arm, head_r, 255)
        self.mark_blocked(centre=centre, radius=self.m(0.25))
        tone = rng.choice([35.0, 60.0, 200.0])

        def draw(img: np.ndarray) -> None:
            D.line(
                img,
                centre,
                np.asarray(centre) + arm,
                max(self.m(0.06), 0.7),
                D.colour_tuple((tone,) * 3),
            )
            D.circle(img, np.asarray(centre) + arm, head_r, D.colour_tuple((tone, tone, tone)))

        self.low.append(draw)

    @_object
    def bin(self, centre) -> None:
        rng = self.rng
        r = self.m(rng.uniform(0.22, 0.35))
        self.cast_disc(centre, r, 1.0)
        self.mark_blocked(centre=centre, radius=r * 1.3)
        palette = [(30, 60, 40), (30, 30, 32), (110, 110, 115), (40, 60, 120), (200, 120, 30)]
        col = np.array(palette[rng.integers(len(palette))], np.float64)
        square = rng.random() < 0.4
        angle = rng.uniform(0, math.pi)

        def draw(img: np.ndarray) -> None:
            if square:
                D.polygon(img, D.rectangle(centre, 2 * r, 2 * r, angle), D.colour_tuple(col))
            else:
                D.circle(img, centre, r, D.colour_tuple(col))
                D.circle(img, centre, r * 0.6, D.colour_tuple(col * 0.6))

        self.low.append(draw)

    @_object
    def bench(self, centre, angle: float) -> None:
        length, width = self.m(self.rng.uniform(1.5, 2.2)), self.m(0.55)
        poly = D.rectangle(centre, length, width, angle)
        self.cast(poly, 0.45)
        self.mark_blocked(poly)
        wood = np.array([130, 95, 60]) * self.rng.uniform(0.7, 1.2)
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

        self.low.append(draw)

    @_object
    def bush(self, centre) -> None:
        rng = self.rng
        parts = [
            (
                np.asarray(centre) + rng.normal(0, 0.5, 2) * self.m(0.6),
                self.m(rng.uniform(0.3, 1.0)),
            )
            for _ in range(rng.integers(1, 6))
        ]
        for c, r in parts:
            self.cast_disc(c, r, 0.6)
            self.mark_blocked(centre=c, radius=r)
        green = np.array([rng.uniform(30, 60), rng.uniform(60, 100), rng.uniform(20, 45)])

        def draw(img: np.ndarray) -> None:
            for c, r in parts:
                D.circle(img, c, r, D.colour_tuple(green * 0.7))
                D.circle(
                    img,
                    np.asarray(c) - self.shadow_dir * r * 0.25,
                    r * 0.7,
                    D.colour_tuple(green * 1.1),
                )

        self.low.append(draw)

    def spots(self, region: np.ndarray, n: int) -> None:
        """Gum spots, stains, manhole covers and drains: flat dark marks of head size."""
        rng = self.rng
        w, h = self.size
        pts = np.stack([rng.uniform(0, w, n), rng.uniform(0, h, n)], 1)
        inside = (
            region[
                np.clip(pts[:, 1].astype(int), 0, h - 1), np.clip(pts[:, 0].astype(int), 0, w - 1)
            ]
            > 0
        )
        pts = pts[inside]
        radii = self.m(rng.choice([0.03, 0.06, 0.1, 0.3], size=len(pts), p=[0.55, 0.3, 0.13, 0.02]))
        tones = rng.uniform(0.45, 0.85, size=len(pts))

        def draw(img: np.ndarray) -> None:
            for p, r, t in zip(pts, radii, tones):
                x, y = int(np.clip(p[0], 0, w - 1)), int(np.clip(p[1], 0, h - 1))
                D.circle(img, p, max(r, 0.5), D.colour_tuple(img[y, x].astype(np.float64) * t))

        self.markings.append(draw)

    # finishing ------------------------------------------------------------------------------
    def finish(self) -> World:
        img = np.clip(self.ground, 0, 255).astype(np.uint8)
        self.ground = None  # free the float canvas early (4K worlds are large)
        for draw in self.markings:
            draw(img)
        soft = None
        if self.shadow.any():
            soft = cv2.GaussianBlur(self.shadow, (0, 0), max(self.m(self.shadow_softness_m), 0.6))
            # shadows are bluish: a per-channel darkening lookup indexed by the shadow's strength
            levels = np.arange(256, dtype=np.float32)[:, None] / 255.0
            factor = 1.0 - levels * np.array([1.0, 0.97, 0.85], np.float32) * self.shadow_strength
            shaded = img.astype(np.float32)
            shaded *= factor[soft]
            img = np.clip(shaded, 0, 255).astype(np.uint8)
        for draw in self.low:
            draw(img)
        for draw in self.tall:
            draw(img)
        blocked = cv2.dilate(np.maximum(self.blocked, self.occluder), np.ones((3, 3), np.uint8))
        return World(
            img,
            self.occluder,
            blocked,
            self.shadow_dir,
            self.sun_elevation,
            self.shadow_strength,
            self.ppm,
            self.kind,
            self.shadow_softness_m,
            tuple(self.light_tint),
            self.placed,
            soft,
        )


def _smooth_path(b: _Builder) -> np.ndarray:
    """A gently curving polyline across the canvas, grown both ways from a random point."""
    rng = b.rng
    w, h = b.size
    start = b.random_point()
    heading = rng.uniform(0, 2 * math.pi)
    step = max(w, h) / 40.0
    halves = []
    for hd in (heading, heading + math.pi):
        q, bend, pts = start.copy(), rng.normal(0, 0.05), []
        for _ in range(80):
            q = q + step * np.array([math.cos(hd), math.sin(hd)])
            hd += bend + rng.normal(0, 0.04)
            pts.append(q)
            if not (-4 * step < q[0] < w + 4 * step and -4 * step < q[1] < h + 4 * step):
                break
        halves.append(pts)
    return np.array(halves[1][::-1] + [start] + halves[0])


def _along(path: np.ndarray, spacing: float, side_offset: float, rng: np.random.Generator):
    """Positions and headings every ``spacing`` px along a polyline, shifted sideways."""
    seg = np.diff(path, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0], np.cumsum(lengths)])
    for s in np.arange(rng.uniform(0, spacing), cum[-1], spacing):
        k = min(int(np.searchsorted(cum, s, side="right") - 1), len(seg) - 1)
        t = (s - cum[k]) / max(lengths[k], 1e-9)
        d = seg[k] / max(lengths[k], 1e-9)
        normal = np.array([-d[1], d[0]])
        yield path[k] + t * seg[k] + normal * side_offset, math.atan2(d[1], d[0])


def _park(b: _Builder) -> None:
    rng = b.rng
    b.paint(b.full_mask(), "grass")
    paths = np.zeros(b.size[::-1], np.uint8)
    for _ in range(int(rng.integers(1, 4))):
        path = _smooth_path(b)
        width = b.m(rng.uniform(2.0, 5.0))
        mask = np.zeros_like(paths)
        cv2.polylines(
            mask,
            [np.round(path * D.ONE).astype(np.int32)],
            False,
            1,
            max(int(width), 1),
            cv2.LINE_8,
            D.SHIFT,
        )
        b.paint(mask, str(rng.choice(["gravel", "gravel", "paving", "asphalt"])))
        paths |= mask
        side = width / 2 + b.m(0.8)
        for p, hd in _along(path, b.m(rng.uniform(8, 20)), side * rng.choice([-1, 1]), rng):
            kind = rng.choice(["bench", "bin", "lamp", "none"], p=[0.35, 0.25, 0.25, 0.15])
            if kind == "bench":
                b.bench(p, hd)
            elif kind == "bin":
                b.bin(p)
            elif kind == "lamp":
                b.lamp(p)
    b.spots(paths, int(b.area_m2() * 0.05))
    for _ in range(rng.poisson(b.area_m2() / 180)):
        p = b.random_point(margin=b.m(3))
        if paths[int(np.clip(p[1], 0, b.size[1] - 1)), int(np.clip(p[0], 0, b.size[0] - 1))] == 0:
            b.tree(p) if rng.random() < 0.6 else b.bush(p)


def _plaza(b: _Builder) -> None:
    rng = b.rng
    w, h = b.size
    b.paint(b.full_mask(), "paving")
    if rng.random() < 0.6:  # a second paving pattern in the middle
        mask = np.zeros((h, w), np.uint8)
        D.polygon(
            mask,
            D.rectangle(
                b.random_point(),
                b.m(rng.uniform(10, 40)),
                b.m(rng.uniform(8, 30)),
                rng.uniform(0, math.pi),
            ),
            1,
            aa=False,
        )
        b.paint(mask, "paving")
    beds = np.zeros((h, w), np.uint8)
    for _ in range(rng.poisson(b.area_m2() / 600)):
        c = b.random_point()
        if rng.random() < 0.5:
            D.circle(beds, c, b.m(rng.uniform(1.5, 4)), 1, aa=False)
        else:
            D.polygon(
                beds,
                D.rectangle(
                    c, b.m(rng.uniform(3, 10)), b.m(rng.uniform(2, 5)), rng.uniform(0, math.pi)
                ),
                1,
                aa=False,
            )
    if beds.any():
        b.paint(beds, "grass")
        ys, xs = np.nonzero(beds)
        for k in rng.choice(
            len(xs), size=min(len(xs), rng.poisson(b.area_m2() / 500) + 1), replace=False
        ):
            b.tree(np.array([xs[k], ys[k]], np.float64))
    b.spots(1 - beds, int(b.area_m2() * rng.uniform(0.2, 1.0)))
    angle = rng.uniform(0, math.pi)
    for _ in range(int(rng.integers(0, 3))):  # bollard rows
        start = b.random_point()
        d = np.array([math.cos(angle), math.sin(angle)])
        gap = b.m(rng.uniform(1.2, 2.5))
        for k in range(int(rng.integers(4, 16))):
            b.bollard(start + d * gap * k)
    for _ in range(rng.poisson(b.area_m2() / 250)):
        choice = rng.choice(["bench", "bin", "lamp", "bush"], p=[0.3, 0.3, 0.25, 0.15])
        p = b.random_point()
        b.bench(p, angle + rng.choice([0, math.pi / 2])) if choice == "bench" else getattr(
            b, choice
        )(p)
    if rng.random() < 0.5:
        _edge_buildings(b, angle)


def _edge_buildings(b: _Builder, angle: float) -> None:
    """A row of buildings along one edge of the canvas."""
    rng = b.rng
    w, h = b.size
    d = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-d[1], d[0]])
    centre = np.array([w / 2, h / 2])
    reach = abs(normal[0]) * w / 2 + abs(normal[1]) * h / 2
    depth = b.m(rng.uniform(8, 20))
    base = centre + normal * rng.choice([-1, 1]) * (reach - depth * rng.uniform(0.1, 0.45))
    span = abs(d[0]) * w + abs(d[1]) * h
    s = -span / 2 - b.m(5)
    while s < span / 2 + b.m(5):
        length = b.m(rng.uniform(8, 25))
        b.building(base + d * (s + length / 2), length - b.m(rng.uniform(0, 1.5)), depth, angle)
        s += length


def _street(b: _Builder) -> None:
    rng = b.rng
    w, h = b.size
    b.paint(b.full_mask(), "paving")
    angle = rng.uniform(0, math.pi)
    d = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-d[1], d[0]])
    centre = np.array([w / 2, h / 2]) + normal * rng.uniform(-0.25, 0.25) * min(w, h)
    road_w = b.m(rng.uniform(6, 14))
    long = 2.0 * math.hypot(w, h)
    road = np.zeros((h, w), np.uint8)
    D.polygon(road, D.rectangle(centre, long, road_w, angle), 1, aa=False)
    b.paint(road, "asphalt")
    white = (225, 225, 220) if rng.random() < 0.8 else (220, 190, 60)
    line_w = max(b.m(0.13), 0.8)

    def markings(img: np.ndarray) -> None:
        for side in (-1, 1):  # kerbs and edge lines
            D.line(
                img,
                centre + normal * side * road_w / 2 - d * long / 2,
                centre + normal * side * road_w / 2 + d * long / 2,
                max(b.m(0.18), 1),
                (170, 168, 160),
            )
            D.line(
                img,
                centre + normal * side * (road_w / 2 - b.m(0.5)) - d * long / 2,
                centre + normal * side * (road_w / 2 - b.m(0.5)) + d * long / 2,
                line_w,
                white,
            )
        dash, gap = b.m(3.0), b.m(6.0)
        for s in np.arange(-long / 2, long / 2, dash + gap):
            D.line(img, centre + d * s, centre + d * (s + dash), line_w, white)
        if zebra:
            for k in range(-int(road_w / b.m(1.0)) // 2, int(road_w / b.m(1.0)) // 2 + 1):
                p = centre + d * zebra_at + normal * k * b.m(1.0)
                D.polygon(img, D.rectangle(p, b.m(3.0), b.m(0.5), angle), white)

    zebra = rng.random() < 0.5
    zebra_at = rng.uniform(-0.3, 0.3) * long / 2
    b.markings.append(markings)
    # parked cars along the kerbs
    for side in (-1, 1):
        if rng.random() < 0.7:
            lane = centre + normal * side * (road_w / 2 - b.m(1.2))
            s = -long / 4
            while s < long / 4:
                if rng.random() < 0.7 and not (zebra and abs(s - zebra_at) < b.m(6)):
                    b.car(lane + d * s, angle + rng.normal(0, 0.02))
                s += b.m(rng.uniform(5.2, 9.0))
    for _ in range(rng.poisson(1.0)):  # cars in the lanes
        b.car(
            centre
            + normal * rng.choice([-1, 1]) * road_w / 4
            + d * rng.uniform(-0.3, 0.3) * long / 2,
            angle,
        )
    walk = b.m(rng.uniform(4.0, 10.0))
    houses = rng.random() < 0.6
    for side in (-1, 1):
        kerb = centre + normal * side * (road_w / 2 + b.m(0.6))
        path = np.stack([kerb - d * long / 2, kerb + d * long / 2])
        spacing = b.m(rng.uniform(8, 16))
        for p, _ in _along(path, spacing, 0.0, rng):
            r = rng.random()
            if r < 0.35:
                b.tree(p + normal * side * b.m(1.0))
            elif r < 0.6:
                b.lamp(p)
            elif r < 0.8:
                b.bollard(p)
            elif r < 0.9:
                b.bin(p + normal * side * b.m(0.6))
        if houses and rng.random() < 0.6:
            depth = b.m(rng.uniform(8, 18))
            base = centre + normal * side * (road_w / 2 + walk + depth / 2)
            s = -long / 4
            while s < long / 4:
                length = b.m(rng.uniform(8, 25))
                b.building(
                    base + d * (s + length / 2), length - b.m(rng.uniform(0, 1.0)), depth, angle
                )
                s += length
    b.spots(1 - road, int(b.area_m2() * rng.uniform(0.1, 0.5)))


def _parking(b: _Builder) -> None:
    rng = b.rng
    w, h = b.size
    b.paint(b.full_mask(), "asphalt")
    angle = rng.uniform(0, math.pi)
    d = np.array([math.cos(angle), math.sin(angle)])
    normal = np.array([-d[1], d[0]])
    centre = np.array([w / 2, h / 2])
    bay_w, bay_l, aisle = b.m(2.5), b.m(5.0), b.m(6.5)
    long = 2.0 * math.hypot(w, h)
    white = (215, 215, 210)
    rows = np.arange(-long / 2, long / 2, 2 * bay_l + aisle)
    fill = rng.uniform(0.2, 0.9)

    def markings(img: np.ndarray) -> None:
        for r0 in rows:
            for s in np.arange(-long / 2, long / 2, bay_w):
                for k in (0, 1):
                    p = centre + normal * (r0 + k * bay_l) + d * s
                    D.line(img, p, p + normal * bay_l, max(b.m(0.12), 0.8), white)

    b.markings.append(markings)
    for r0 in rows:
        for s in np.arange(-long / 2, long / 2, bay_w):
            for k in (0, 1):
                p = centre + normal * (r0 + k * bay_l + bay_l / 2) + d * (s + bay_w / 2)
                if (
                    -b.m(3) < p[0] < w + b.m(3)
                    and -b.m(3) < p[1] < h + b.m(3)
                    and rng.random() < fill
                ):
                    b.car(p, angle + math.pi / 2 + rng.normal(0, 0.03))
    islands = np.zeros((h, w), np.uint8)
    for _ in range(rng.poisson(b.area_m2() / 900)):
        c = b.random_point()
        D.polygon(
            islands,
            D.rectangle(c, b.m(rng.uniform(4, 12)), b.m(rng.uniform(2, 4)), angle),
            1,
            aa=False,
        )
        b.tree(c) if rng.random() < 0.7 else b.lamp(c)
    if islands.any():
        b.paint(islands, "grass")
    for _ in range(rng.poisson(b.area_m2() / 400)):
        b.lamp(b.random_point())


_LAYOUTS = {"park": _park, "plaza": _plaza, "street": _street, "parking": _parking}


def build_world(
    rng: np.random.Generator,
    size: tuple[int, int],
    px_per_m: float,
    kind: str | None = None,
    flat: bool = False,
    ground: str = "temperate",
    lighting: str = "midday",
    distractors: str | None = None,
    distractor_density: float = 1.0,
) -> World:
    """Build a world canvas of ``size`` (width, height) at ``px_per_m``; ``kind`` is drawn if None.

    ``ground``, ``lighting`` and ``distractors`` name the style families (None: no extra
    distractors). ``flat=True`` keeps only the ground, its markings and spots (no objects,
    shadows, occluders or distractors).
    """
    if kind is None:
        kind = str(rng.choice(KINDS, p=[0.3, 0.3, 0.25, 0.15]))
    builder = _Builder(rng, size, px_per_m, kind, flat, ground, lighting)
    _LAYOUTS[kind](builder)
    if distractors is not None and not flat and distractor_density > 0:
        builder.placed = scatter_distractors(builder, distractors, distractor_density)
    return builder.finish()
