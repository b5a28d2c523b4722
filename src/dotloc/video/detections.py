"""Per-frame detections and the track view that video outputs read.

Detections are (N, 3) float arrays of x, y, confidence in frame pixels. :class:`TrackView` is
what counting and drawing read of a tracked person (:class:`dotloc.tracking.tracker.Track` has
these attributes), so that ``dotloc.video`` needs no tracker.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from dotloc.errors import ConfigError


class TrackView(Protocol):
    """A tracked person as line counting and drawing see it (current-frame pixels)."""

    id: int
    x: float
    y: float
    confidence: float
    missed: int
    confirmed: bool
    history: list[tuple[float, float]]


def as_detections(detections: np.ndarray | None) -> np.ndarray:
    """Detections as a float (N, 3) array of x, y, confidence (confidence 1 if only x, y given)."""
    if detections is None:
        return np.zeros((0, 3))
    det = np.asarray(detections, dtype=float)
    if det.size == 0:
        return np.zeros((0, 3))
    if det.ndim != 2 or det.shape[1] < 2:
        raise ConfigError(
            f"Detections must be an (N, 3) array of x, y, confidence; got shape {det.shape}."
        )
    if det.shape[1] == 2:
        det = np.concatenate([det, np.ones((det.shape[0], 1))], axis=1)
    if not np.isfinite(det[:, :2]).all():
        raise ConfigError("Detections contain NaN or infinite coordinates.")
    return det[:, :3]
