"""Drawing: annotated frames (as in the paper's figure), the mini-map inset, density heatmaps.

:func:`annotate_frame` draws on a copy of a BGR uint8 frame: detections as red dots, the
white threshold line, each confirmed track's tail, the running count per direction
(top right) and, optionally, a mini-map inset (top left) of people mapped to the ground
(:func:`draw_minimap`: north up, metres, with a scale bar and the drone's position and heading).

:func:`density_grid` / :func:`save_density_heatmap` turn ground positions into a crowd-density
map in people per square metre: a histogram on ``cell_m`` cells smoothed by a Gaussian of
``sigma_m`` metres, drawn with matplotlib (metres on both axes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np
from scipy.ndimage import gaussian_filter

from dotloc.errors import ConfigError
from dotloc.video.detections import TrackView

RED = (0, 0, 255)
WHITE = (255, 255, 255)
YELLOW = (0, 255, 255)
GREEN = (0, 200, 0)
BLACK = (0, 0, 0)


def _track_colour(track_id: int) -> tuple[int, int, int]:
    """A stable, bright BGR colour per track id (golden-ratio hue steps)."""
    hue = int((track_id * 0.618033988749895 % 1.0) * 179)
    hsv = np.uint8([[[hue, 200, 255]]])
    return tuple(int(v) for v in cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR)[0, 0])


def _text(image: np.ndarray, text: str, org: tuple[int, int], scale: float, colour=WHITE) -> None:
    thick = max(1, round(scale * 2))
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, BLACK, thick + 2, cv2.LINE_AA)
    cv2.putText(image, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick, cv2.LINE_AA)


def _nice_length(target: float) -> float:
    """A round length (1, 2 or 5 times a power of ten) at most ``target``."""
    if target <= 0:
        return 1.0
    power = 10 ** math.floor(math.log10(target))
    for m in (5, 2, 1):
        if m * power <= target:
            return m * power
    return power


def draw_minimap(
    image: np.ndarray,
    mapped: np.ndarray,
    current: np.ndarray | None = None,
    drone: tuple[float, float] | None = None,
    heading_deg: float | None = None,
    size_frac: float = 0.3,
    min_span_m: float = 20.0,
) -> np.ndarray:
    """Draw, in place, a north-up mini-map in the top-left corner of ``image``; returns it.

    ``mapped`` (N, 2) east/north metres of people on the map (red, on top), ``current`` (M, 2)
    of the people in this frame (yellow), ``drone`` the drone's east/north (green, with a heading
    tick). NaN rows are not drawn. The view fits all points, at least ``min_span_m`` wide.
    """
    h, w = image.shape[:2]
    side = max(40, int(min(h, w) * size_frac))
    pad = max(4, side // 12)
    layers = [np.asarray(a, float).reshape(-1, 2) for a in (mapped, current) if a is not None]
    if drone is not None:
        layers.append(np.asarray(drone, float).reshape(1, 2))
    allp = np.concatenate(layers) if layers else np.zeros((0, 2))
    allp = allp[np.isfinite(allp).all(axis=1)]
    if len(allp):
        lo, hi = allp.min(axis=0), allp.max(axis=0)
    else:
        lo = hi = np.zeros(2)
    span = max(float((hi - lo).max()) * 1.1, min_span_m)
    centre = (lo + hi) / 2.0
    k = (side - 2 * pad) / span

    def to_px(en: np.ndarray) -> np.ndarray:
        en = np.asarray(en, float).reshape(-1, 2)
        u = pad + (en[:, 0] - (centre[0] - span / 2)) * k
        v = pad + ((centre[1] + span / 2) - en[:, 1]) * k
        return np.stack([u, v], axis=1)

    roi = image[:side, :side]
    roi[:] = (roi.astype(np.float32) * 0.35 + 30).astype(np.uint8)
    cv2.rectangle(roi, (0, 0), (side - 1, side - 1), WHITE, 1)
    dot = max(1, side // 100)
    for arr, colour, radius in ((current, YELLOW, dot), (mapped, RED, dot + 1)):
        if arr is None:
            continue
        pts = to_px(arr)
        for u, v in pts[np.isfinite(pts).all(axis=1)]:
            cv2.circle(roi, (round(u), round(v)), radius, colour, -1, cv2.LINE_AA)
    if drone is not None and np.isfinite(drone).all():
        ((u, v),) = to_px(drone)
        c = (round(u), round(v))
        cv2.circle(roi, c, dot + 2, GREEN, -1, cv2.LINE_AA)
        if heading_deg is not None and math.isfinite(heading_deg):
            a = math.radians(heading_deg)
            tip = (
                round(u + math.sin(a) * 4 * (dot + 2)),
                round(v - math.cos(a) * 4 * (dot + 2)),
            )
            cv2.line(roi, c, tip, GREEN, max(1, dot), cv2.LINE_AA)
    bar_m = _nice_length(span / 3)
    y = side - pad
    cv2.line(roi, (pad, y), (pad + round(bar_m * k), y), WHITE, max(1, dot))
    _text(roi, f"{bar_m:g} m", (pad, y - pad // 2), max(0.3, side / 600))
    _text(roi, "N", (side - 2 * pad, 2 * pad), max(0.3, side / 600))
    return image


def annotate_frame(
    frame: np.ndarray,
    detections: np.ndarray | None,
    tracks: Sequence[TrackView] = (),
    line_y: float | None = None,
    counts: dict[str, int] | None = None,
    minimap: dict | None = None,
) -> np.ndarray:
    """An annotated copy of a BGR uint8 ``frame`` (see module docs).

    ``minimap``, when given, holds the keyword arguments of :func:`draw_minimap`
    (``mapped``, ``current``, ``drone``, ``heading_deg``, ...).
    """
    frame = np.asarray(frame)
    if frame.ndim == 2:
        frame = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ConfigError(
            f"annotate_frame needs a BGR uint8 frame; got {frame.dtype} {frame.shape}."
        )
    out = frame.copy()
    h, w = out.shape[:2]
    unit = max(1, round(min(h, w) / 400))
    for t in tracks:
        if t.confirmed and len(t.history) > 1:
            pts = np.round(np.asarray(t.history)).astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(out, [pts], False, _track_colour(t.id), unit, cv2.LINE_AA)
    if line_y is not None:
        y = round(line_y)
        cv2.line(out, (0, y), (w - 1, y), WHITE, unit)
    if detections is not None and len(detections):
        for x, yy in np.asarray(detections, float)[:, :2]:
            cv2.circle(out, (round(x), round(yy)), 2 * unit, RED, -1, cv2.LINE_AA)
    if counts is not None:
        scale = max(0.4, min(h, w) / 700)
        text = "  ".join(f"{k}: {v}" for k, v in counts.items())
        (tw, th), _ = cv2.getTextSize(
            text, cv2.FONT_HERSHEY_SIMPLEX, scale, max(1, round(scale * 2))
        )
        _text(out, text, (w - tw - 10 * unit, th + 10 * unit), scale)
    if minimap is not None:
        draw_minimap(out, **minimap)
    return out


class DensityGrid(NamedTuple):
    """A density map: ``density`` (rows = north, from south to north) in people per m^2."""

    density: np.ndarray
    extent: tuple[float, float, float, float]
    cell_m: float
    n_points: int
    n_skipped: int


def density_grid(
    east: np.ndarray, north: np.ndarray, cell_m: float = 1.0, sigma_m: float = 2.0
) -> DensityGrid:
    """Smoothed people-per-m^2 grid of ground positions; NaN positions are skipped and counted.

    The grid extends ``3 * sigma_m`` past the points, so the smoothing keeps (almost all of) the
    mass: ``density.sum() * cell_m**2`` is the number of points.
    """
    if cell_m <= 0 or sigma_m < 0:
        raise ConfigError(
            f"density grid needs cell_m > 0 and sigma_m >= 0; got {cell_m}, {sigma_m}."
        )
    e, n = np.asarray(east, float).ravel(), np.asarray(north, float).ravel()
    ok = np.isfinite(e) & np.isfinite(n)
    e, n = e[ok], n[ok]
    margin = 3.0 * sigma_m + cell_m
    if len(e):
        e0, e1, n0, n1 = e.min() - margin, e.max() + margin, n.min() - margin, n.max() + margin
    else:
        e0, e1, n0, n1 = -margin, margin, -margin, margin
    nx = max(1, math.ceil((e1 - e0) / cell_m))
    ny = max(1, math.ceil((n1 - n0) / cell_m))
    e1, n1 = e0 + nx * cell_m, n0 + ny * cell_m
    hist, _, _ = np.histogram2d(n, e, bins=(ny, nx), range=((n0, n1), (e0, e1)))
    if sigma_m > 0:
        hist = gaussian_filter(hist, sigma_m / cell_m, mode="constant")
    return DensityGrid(hist / cell_m**2, (e0, e1, n0, n1), cell_m, int(ok.sum()), int((~ok).sum()))


def save_density_heatmap(
    east: np.ndarray,
    north: np.ndarray,
    path: str | Path,
    cell_m: float = 1.0,
    sigma_m: float = 2.0,
    title: str = "Crowd density",
    dpi: int = 120,
) -> DensityGrid:
    """Write a PNG heatmap of :func:`density_grid` to ``path``; returns the grid."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    grid = density_grid(east, north, cell_m, sigma_m)
    fig = Figure(figsize=(6.4, 5.4), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    im = ax.imshow(grid.density, origin="lower", extent=grid.extent, cmap="inferno", aspect="equal")
    fig.colorbar(im, ax=ax, label="people / m$^2$")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    skipped = f", {grid.n_skipped} unmappable" if grid.n_skipped else ""
    ax.set_title(f"{title} ({grid.n_points} people{skipped})")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return grid
