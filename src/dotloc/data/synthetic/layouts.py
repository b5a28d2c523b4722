"""Scene layouts: how a world of each kind is laid out (surfaces, markings, objects).

- ``park``: lawn crossed by gravel/paved paths, trees, bushes, benches, bins, lamps;
- ``plaza``: paving, flower/grass beds with trees, bollard rows, benches, bins, lamps, buildings;
- ``street``: an asphalt road with lane lines and a zebra crossing, kerbs, parked cars,
  pavements with trees, lamps, bollards and buildings alongside;
- ``parking``: an asphalt lot with bay lines, cars, grass islands with trees, lamps.

A layout paints surfaces by role on a :class:`.canvas.WorldBuilder` (the ground family picks the
textures) and places objects through :mod:`.objects`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import cv2
import numpy as np

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic import objects
from dotloc.data.synthetic.canvas import WorldBuilder

KINDS = ("park", "plaza", "street", "parking")

#: what a plaza scatters besides benches
PLACERS: dict[str, Callable[[WorldBuilder, np.ndarray], None]] = {
    "bin": objects.bin,
    "lamp": objects.lamp,
    "bush": objects.bush,
}


def _axes(angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors along ``angle`` and across it (90 degrees anticlockwise in image axes)."""
    d = np.array([math.cos(angle), math.sin(angle)])
    return d, np.array([-d[1], d[0]])


def _ground_and_axes(b: WorldBuilder, role: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Cover the canvas with ``role`` and draw the layout's main angle: (angle, along, across)."""
    b.paint(b.full_mask(), role)
    angle = b.rng.uniform(0, math.pi)
    return (angle, *_axes(angle))


def _smooth_path(b: WorldBuilder) -> np.ndarray:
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


def _along(
    path: np.ndarray, spacing: float, side_offset: float, rng: np.random.Generator
) -> Iterator[tuple[np.ndarray, float]]:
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


def _park(b: WorldBuilder) -> None:
    """Lawn crossed by gravel/paved paths with benches, bins and lamps; trees and bushes."""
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
                objects.bench(b, p, hd)
            elif kind == "bin":
                objects.bin(b, p)
            elif kind == "lamp":
                objects.lamp(b, p)
    objects.spots(b, paths, int(b.area_m2() * 0.05))
    for _ in range(rng.poisson(b.area_m2() / 180)):
        p = b.random_point(margin=b.m(3))
        if paths[int(np.clip(p[1], 0, b.size[1] - 1)), int(np.clip(p[0], 0, b.size[0] - 1))] == 0:
            objects.tree(b, p) if rng.random() < 0.6 else objects.bush(b, p)


def _plaza(b: WorldBuilder) -> None:
    """Paving, flower/grass beds with trees, bollard rows, benches, bins, lamps, buildings."""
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
            objects.tree(b, np.array([xs[k], ys[k]], np.float64))
    objects.spots(b, 1 - beds, int(b.area_m2() * rng.uniform(0.2, 1.0)))
    angle = rng.uniform(0, math.pi)
    for _ in range(int(rng.integers(0, 3))):  # bollard rows
        start = b.random_point()
        d = np.array([math.cos(angle), math.sin(angle)])
        gap = b.m(rng.uniform(1.2, 2.5))
        for k in range(int(rng.integers(4, 16))):
            objects.bollard(b, start + d * gap * k)
    for _ in range(rng.poisson(b.area_m2() / 250)):
        choice = rng.choice(["bench", "bin", "lamp", "bush"], p=[0.3, 0.3, 0.25, 0.15])
        p = b.random_point()
        if choice == "bench":
            objects.bench(b, p, angle + rng.choice([0, math.pi / 2]))
        else:
            PLACERS[choice](b, p)
    if rng.random() < 0.5:
        _edge_buildings(b, angle)


def _edge_buildings(b: WorldBuilder, angle: float) -> None:
    """A row of buildings along one edge of the canvas."""
    rng = b.rng
    w, h = b.size
    d, normal = _axes(angle)
    centre = np.array([w / 2, h / 2])
    reach = abs(normal[0]) * w / 2 + abs(normal[1]) * h / 2
    depth = b.m(rng.uniform(8, 20))
    base = centre + normal * rng.choice([-1, 1]) * (reach - depth * rng.uniform(0.1, 0.45))
    span = abs(d[0]) * w + abs(d[1]) * h
    s = -span / 2 - b.m(5)
    while s < span / 2 + b.m(5):
        length = b.m(rng.uniform(8, 25))
        objects.building(
            b, base + d * (s + length / 2), length - b.m(rng.uniform(0, 1.5)), depth, angle
        )
        s += length


def _street(b: WorldBuilder) -> None:
    """A road with lane lines, a zebra crossing, parked cars; pavements, furniture and houses."""
    rng = b.rng
    w, h = b.size
    angle, d, normal = _ground_and_axes(b, "paving")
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
                    objects.car(b, lane + d * s, angle + rng.normal(0, 0.02))
                s += b.m(rng.uniform(5.2, 9.0))
    for _ in range(rng.poisson(1.0)):  # cars in the lanes
        objects.car(
            b,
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
                objects.tree(b, p + normal * side * b.m(1.0))
            elif r < 0.6:
                objects.lamp(b, p)
            elif r < 0.8:
                objects.bollard(b, p)
            elif r < 0.9:
                objects.bin(b, p + normal * side * b.m(0.6))
        if houses and rng.random() < 0.6:
            depth = b.m(rng.uniform(8, 18))
            base = centre + normal * side * (road_w / 2 + walk + depth / 2)
            s = -long / 4
            while s < long / 4:
                length = b.m(rng.uniform(8, 25))
                objects.building(
                    b, base + d * (s + length / 2), length - b.m(rng.uniform(0, 1.0)), depth, angle
                )
                s += length
    objects.spots(b, 1 - road, int(b.area_m2() * rng.uniform(0.1, 0.5)))


def _parking(b: WorldBuilder) -> None:
    """An asphalt lot with bay lines and parked cars, grass islands with trees, lamps."""
    rng = b.rng
    w, h = b.size
    angle, d, normal = _ground_and_axes(b, "asphalt")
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
                    objects.car(b, p, angle + math.pi / 2 + rng.normal(0, 0.03))
    islands = np.zeros((h, w), np.uint8)
    for _ in range(rng.poisson(b.area_m2() / 900)):
        c = b.random_point()
        D.polygon(
            islands,
            D.rectangle(c, b.m(rng.uniform(4, 12)), b.m(rng.uniform(2, 4)), angle),
            1,
            aa=False,
        )
        objects.tree(b, c) if rng.random() < 0.7 else objects.lamp(b, c)
    if islands.any():
        b.paint(islands, "grass")
    for _ in range(rng.poisson(b.area_m2() / 400)):
        objects.lamp(b, b.random_point())


#: layout name -> the function that lays it out on a builder
LAYOUTS: dict[str, Callable[[WorldBuilder], None]] = {
    "park": _park,
    "plaza": _plaza,
    "street": _street,
    "parking": _parking,
}
