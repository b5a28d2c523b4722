"""A world's canvas: the builder that layouts and object placers draw into, and its result.

A :class:`WorldBuilder` holds, for one world, a float ground canvas, a shadow mask, the
``occluder`` and ``blocked`` masks and three layers of deferred drawing (``markings`` on the
ground, ``low`` objects, ``tall`` objects); :meth:`WorldBuilder.finish` composes them into a
:class:`World`. The scene layouts (:mod:`.layouts`), the object placers (:mod:`.objects`) and the
distractors (:mod:`.distractors`) all draw through a builder.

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
from dotloc.data.synthetic.lighting import LIGHTING
from dotloc.data.synthetic.textures import GROUND_FAMILIES, GROUND_TEXTURES

#: a deferred drawing step: draws into the (H, W, 3) uint8 canvas
Draw = Callable[[np.ndarray], None]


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


class WorldBuilder:
    """Accumulates ground, shadows, masks and deferred object drawing for one world.

    ``rng`` is the world's random generator (every draw of a layout, object or distractor comes
    from it, in order), ``size`` the canvas (width, height), ``px_per_m`` its scale, ``kind``
    the layout's name. ``flat=True`` marks a world of ground, markings and spots only: the
    object placers of :mod:`.objects` then do nothing. ``ground`` and ``lighting`` name the
    style families (:data:`.textures.GROUND_FAMILIES`, :data:`.lighting.LIGHTING`).

    Drawing code appends to ``markings`` (flat marks, drawn before shadows), ``low`` (objects
    below the tall ones) or ``tall`` (trees, roofs, parasols), draws shadows into ``shadow`` (255
    = full shadow) and marks ``occluder`` / ``blocked``; ``placed`` counts the distractors.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        size: tuple[int, int],
        px_per_m: float,
        kind: str,
        flat: bool = False,
        ground: str = "temperate",
        lighting: str = "midday",
    ) -> None:
        self.rng, self.size, self.ppm, self.kind, self.flat = rng, size, px_per_m, kind, flat
        self.textures = GROUND_FAMILIES[ground]
        self.placed: dict[str, int] = {}
        w, h = size
        self.ground = np.zeros((h, w, 3), np.float32)
        self.shadow = np.zeros((h, w), np.uint8)
        self.occluder = np.zeros((h, w), np.uint8)
        self.blocked = np.zeros((h, w), np.uint8)
        self.markings: list[Draw] = []
        self.low: list[Draw] = []
        self.tall: list[Draw] = []
        az = rng.uniform(0, 2 * math.pi)
        self.shadow_dir = np.array([math.cos(az), math.sin(az)])
        light = LIGHTING[lighting]
        self.sun_elevation = math.radians(rng.uniform(*light.elevation_deg))
        self.shadow_strength = rng.uniform(*light.strength)
        self.shadow_softness_m = rng.uniform(*light.softness_m)
        self.light_tint = light.tint

    # geometry helpers ---------------------------------------------------------------------
    def m(self, metres: float) -> float:
        """``metres`` in canvas pixels."""
        return metres * self.ppm

    def area_m2(self) -> float:
        """The canvas's area in square metres."""
        w, h = self.size
        return w * h / self.ppm**2

    def random_point(self, margin: float = 0.0) -> np.ndarray:
        """A uniform point (x, y) on the canvas grown by ``margin`` pixels on every side."""
        w, h = self.size
        return np.array(
            [self.rng.uniform(-margin, w + margin), self.rng.uniform(-margin, h + margin)]
        )

    def offset(self, height_m: float) -> np.ndarray:
        """Where the shadow of a point ``height_m`` up lands, relative to it (pixels)."""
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
        """Mark a polygon ``poly`` (N, 2) and/or a disc as ground where nobody is placed."""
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
        """A mask (H, W uint8) of the whole canvas."""
        return np.ones(self.size[::-1], np.uint8)

    def finish(self) -> World:
        """Compose ground, markings, soft shadows, low and tall objects into the :class:`World`."""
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
