"""Neighbour support: a weak point is kept when a confident one stands next to it.

People stand in groups, and a detector's confidence drops where they stand close together (the
peaks of neighbours share their heat-map), while the things it mistakes for people (a bin, a
sign, a stone) stand alone and can score high. With neighbour support a frame's points are kept
in two ways:

- a point whose confidence reaches ``isolated_threshold`` is kept wherever it is (a *seed*);
- a point between the extraction threshold and ``isolated_threshold`` is kept only when a seed
  lies within ``radius`` pixels of it (at most that far).

One hop: a supported point does not support others, so the result does not depend on the order
of the points and a chain of weak points cannot grow away from its seed. Without
``isolated_threshold`` (``None``) every point above the extraction threshold is kept, as before.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from scipy.spatial import cKDTree

from dotloc.errors import ConfigError

#: pixels within which a confident point supports a weak one, unless a model or option says
DEFAULT_SUPPORT_RADIUS = 20.0


def check_support(threshold: float, isolated_threshold: float | None, radius: float) -> None:
    """Refuse an ``isolated_threshold`` that is not above ``threshold`` and below 1, or a
    ``support_radius`` that is not a positive number of pixels (checked even with support off,
    so a mistyped radius is not silently kept for later).

    Raises:
        ConfigError: naming the option and what to write instead.
    """
    ok = isinstance(radius, (int, float)) and not isinstance(radius, bool) and math.isfinite(radius)
    if not (ok and radius > 0):
        raise ConfigError(
            f"support_radius={radius!r}: the distance in pixels within which a confident point "
            f"supports a weak one must be a positive number; e.g. support_radius=20."
        )
    if isolated_threshold is None:
        return
    number = isinstance(isolated_threshold, (int, float)) and not isinstance(isolated_threshold, bool)
    if not (number and threshold < isolated_threshold < 1):
        raise ConfigError(
            f"isolated_threshold={isolated_threshold!r}: the confidence a point without a "
            f"confident neighbour needs must lie between the threshold ({threshold}) and 1; "
            f"e.g. isolated_threshold=0.45, or none to keep every point above the threshold."
        )


def supported(points: np.ndarray | torch.Tensor, isolated_threshold: float, radius: float) -> np.ndarray:
    """Which of one frame's points (N, 3: x, y, confidence) neighbour support keeps: (N,) bool."""
    pts = points.detach().cpu().numpy() if isinstance(points, torch.Tensor) else np.asarray(points)
    score = pts[:, 2] if len(pts) else np.zeros(0)
    seed = score >= isolated_threshold
    keep = seed.copy()
    weak = np.flatnonzero(~seed)
    if weak.size and seed.any():
        distance, _ = cKDTree(pts[seed, :2]).query(pts[weak, :2], k=1, distance_upper_bound=radius * (1 + 1e-9))
        keep[weak] = np.isfinite(distance)
    return keep


def apply_support(
    points: torch.Tensor, isolated_threshold: float | None, radius: float = DEFAULT_SUPPORT_RADIUS
) -> torch.Tensor:
    """One frame's points without the unsupported weak ones (all of them when
    ``isolated_threshold`` is None)."""
    if isolated_threshold is None or points.shape[0] == 0:
        return points
    mask = torch.from_numpy(supported(points, isolated_threshold, radius))
    return points[mask.to(points.device)]
