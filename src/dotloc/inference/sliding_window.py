"""Sliding window: the frame cut into N x M tiles, each run through the model on its own.

This is the paper's "Dot + SW" baseline (2 x 2 tiles for Full HD, 4 x 4 for 4K): the network
sees every tile at the resolution it is given, instead of the whole frame brought down by a
stem. Each tile is passed through the model exactly as a whole image would be (the model pads
it internally and its stem reduces it by f), and its points are moved back by the tile's
offset. With a ``none``-stem model (f = 1) every tile is seen at full resolution, as in the
paper; :func:`dotloc.inference.predict_points` can also resize each tile to a fixed network
input size (``input_size=``).

Geometry (per axis, ``L`` pixels, ``n`` tiles, ``overlap`` o, alignment a = the model's f):

- Core boundaries ``b_k = round(k * L / n)``, rounded to a multiple of a, ``b_0 = 0``,
  ``b_n = L``. The cores ``[b_k, b_k+1)`` partition the frame.
- Each window is its core grown by ``e = ceil(o / 2 / a) * a`` pixels on both sides, all windows
  of one size (the largest core plus ``2e``, plus ``(L - size) mod a``), shifted inwards at the
  frame's border. Windows start on multiples of a, so a tile's mask cells lie on the whole
  frame's grid, and one size means tiles batch together and fit a fixed-size ONNX graph.
- A point found in a tile is kept only if it lies in that tile's core (the outermost cores
  reach to infinity, so nothing falls off the frame's edge). Cores are disjoint and cover the
  plane, so a point on a seam or in an overlap is counted exactly once, and none is dropped
  that the tile owning its position found.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import pairwise
from typing import NamedTuple

import torch

from dotloc.errors import ConfigError
from dotloc.option_types import tile_counts

INF = float("inf")


class Tile(NamedTuple):
    """One window of a tiling: pixels ``[x0, x1) x [y0, y1)`` of the frame, and its core.

    The core ``[core_x0, core_x1) x [core_y0, core_y1)`` is where this tile's points are
    kept; the outermost cores extend to +-infinity.
    """

    x0: int
    y0: int
    x1: int
    y1: int
    core_x0: float
    core_y0: float
    core_x1: float
    core_y1: float

    @property
    def width(self) -> int:
        return self.x1 - self.x0

    @property
    def height(self) -> int:
        return self.y1 - self.y0

    def in_core(self, points: torch.Tensor) -> torch.Tensor:
        """Boolean mask of the rows of ``points`` (N, >=2 in frame pixels) inside the core."""
        x, y = points[:, 0], points[:, 1]
        return (x >= self.core_x0) & (x < self.core_x1) & (y >= self.core_y0) & (y < self.core_y1)


#: The grid parser of every command (:func:`dotloc.option_types.tile_counts`), by its old name.
as_tile_counts = tile_counts


def overlap_pixels(overlap: float, core: int) -> int:
    """Overlap in pixels: ``overlap`` < 1 is a fraction of the core size, >= 1 is pixels."""
    if (
        isinstance(overlap, bool)
        or not isinstance(overlap, (int, float))
        or not math.isfinite(overlap)
    ):
        raise ConfigError(f"overlap must be a number of pixels or a fraction; got {overlap!r}.")
    if overlap < 0:
        raise ConfigError(f"overlap must be >= 0 (pixels, or a fraction below 1); got {overlap}.")
    if overlap < 1:
        return round(overlap * core)
    if overlap != int(overlap):
        raise ConfigError(
            f"overlap={overlap} is neither a fraction below 1 nor a whole number of pixels."
        )
    return int(overlap)


def _axis(
    length: int, n: int, overlap: float, align: int, name: str
) -> list[tuple[int, int, float, float]]:
    """(start, stop, core_start, core_stop) of the ``n`` windows along one axis."""
    if length < n * align:
        raise ConfigError(
            f"Cannot cut {length} pixels of {name} into {n} tiles of at least {align} pixels "
            f"(the model's factor); use fewer tiles."
        )
    bounds = [0] + [round(k * length / n / align) * align for k in range(1, n)] + [length]
    if any(b1 - b0 < align for b0, b1 in pairwise(bounds)):
        # rounding left a tile under ``align`` (78 px, 8 tiles, align 8: the last gets 6);
        # share the whole aligned units instead, at least one per tile as length >= n * align
        units = length // align
        bounds = [0] + [round(k * units / n) * align for k in range(1, n)] + [length]
    if any(b1 - b0 < align for b0, b1 in pairwise(bounds)):
        raise ConfigError(
            f"{n} tiles over {length} pixels of {name} leave an empty tile; use fewer."
        )
    core = max(b1 - b0 for b0, b1 in pairwise(bounds))
    o = overlap_pixels(overlap, core)
    if n > 1 and o >= core:
        raise ConfigError(
            f"overlap of {o} pixels is not smaller than a tile's core ({core} pixels of {name}); "
            f"use a smaller overlap or fewer tiles."
        )
    grow = math.ceil(o / 2 / align) * align if n > 1 else 0
    size = min(length, core + 2 * grow)
    size += (length - size) % align  # so that the last window, ending at the border, is aligned
    axis = []
    for k in range(n):
        start = min(max(bounds[k] - grow, 0), length - size)
        stop = start + size
        lo = -INF if k == 0 else float(bounds[k])
        hi = INF if k == n - 1 else float(bounds[k + 1])
        axis.append((start, stop, lo, hi))
    return axis


def tile_grid(
    width: int,
    height: int,
    tiles: int | Sequence[int] = (4, 4),
    overlap: float = 0,
    align: int = 1,
) -> list[Tile]:
    """The windows of an N x M sliding window over a ``width`` x ``height`` frame, row by row.

    Args:
        width, height: frame size in pixels.
        tiles: (columns, rows), or one int for a square grid (4 -> 4 x 4, the paper's 4K setting).
        overlap: at least this many pixels are shared by neighbouring windows (>= 1: pixels,
            < 1: a fraction of a tile's core). Each window reaches ``overlap / 2`` (rounded up to
            a multiple of ``align``) past each of its inner seams.
        align: windows start on multiples of this (pass the model's factor f).
    """
    nx, ny = tile_counts(tiles)
    if align < 1:
        raise ConfigError(f"align must be >= 1; got {align}.")
    xs = _axis(int(width), nx, overlap, align, "width")
    ys = _axis(int(height), ny, overlap, align, "height")
    return [
        Tile(x0, y0, x1, y1, cx0, cy0, cx1, cy1)
        for (y0, y1, cy0, cy1) in ys
        for (x0, x1, cx0, cx1) in xs
    ]


def whole_frame(width: int, height: int) -> Tile:
    """The one "tile" of the full-frame strategy: the whole frame, keeping every point."""
    return Tile(0, 0, int(width), int(height), -INF, -INF, INF, INF)


def merge_tile_points(points: Sequence[torch.Tensor], tiles: Sequence[Tile]) -> torch.Tensor:
    """One frame's points from its tiles' points.

    Args:
        points: per tile, an (N, 3) tensor of x, y in that tile's pixels and confidence.
        tiles: the tiles, as from :func:`tile_grid`.

    Returns:
        (M, 3) points in frame pixels: each tile's points moved by its offset, kept where they
        fall in that tile's core, so a point seen by several overlapping tiles counts once.
    """
    if len(points) != len(tiles):
        raise ValueError(f"got points of {len(points)} tiles for {len(tiles)} tiles")
    kept = []
    for pts, tile in zip(points, tiles):
        moved = pts.clone()
        moved[:, 0] += tile.x0
        moved[:, 1] += tile.y0
        kept.append(moved[tile.in_core(moved)])
    if not kept:
        return torch.zeros((0, 3))
    return torch.cat(kept)
