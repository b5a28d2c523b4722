"""Appearance of a tracked person: the colours around its head point (re-identification).

Seen from 30-100 m a person is a head on a torso a few pixels to a few tens of pixels across:
too small for a learned re-identification network, but the colours of hair / hat and of the
clothes around it tell neighbours apart. :func:`describe` samples, around each point, a disc
(the head, radius ``head_m / 2``) and a ring (shoulders and clothes, out to ``body_m``) in CIE
L*a*b* and returns their mean colours: six numbers per person, independent of the person's
heading and of the camera's yaw (both are rotations about the point). The ring's colour is
kept as a mean over angles, so a person turning does not change it.

:func:`appearance_distance` compares descriptors: the Euclidean L*a*b* distance of the two
parts, averaged, in L*a*b* units (about 2.3 is a just-noticeable difference).

Pixel sizes come from the frame's scale (pixels per metre, from the altitude); without one the
radii in pixels given as ``head_px`` / ``body_px`` are used.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from dotloc.errors import ConfigError

#: descriptor length: mean L*a*b* of the head disc, then of the body ring
DIMENSIONS = 6


@dataclass(frozen=True)
class AppearanceOptions:
    """How a person's colours are sampled and how much they weigh in association.

    ``weight``: cost added per L*a*b* unit of appearance distance, relative to the distance
    cost (which is distance / gate, 0..1). ``max_distance``: pairs whose appearance differs by
    more are not matched (``None``: no appearance gate). ``unmatched_distance``: with
    ``assignment: min_cost``, a pair at the gate with this colour difference costs as much as
    leaving the track and the detection unmatched. ``momentum``: how much of a track's
    descriptor is kept per matched frame (an exponential moving average). ``head_m`` /
    ``body_m`` are metres on the camera's ground (0.16 / 0.28 m: 0.2 / 0.35 m of the synthetic
    world, where they were chosen, which is drawn at 4/5 of the camera's scale:
    :mod:`dotloc.data.synthetic.camera`); ``head_px`` / ``body_px`` are used without a scale.
    """

    weight: float = 0.02
    max_distance: float | None = None
    unmatched_distance: float = 20.0
    momentum: float = 0.7
    head_m: float = 0.16
    body_m: float = 0.28
    head_px: float = 2.5
    body_px: float = 6.0

    def __post_init__(self) -> None:
        rules = [
            ("weight", self.weight >= 0, "must be >= 0"),
            ("max_distance", self.max_distance is None or self.max_distance > 0,
             "must be positive or null"),
            ("momentum", 0.0 <= self.momentum < 1.0, "must lie in [0, 1)"),
            *((name, getattr(self, name) > 0, "must be positive")
              for name in ("head_m", "body_m", "head_px", "body_px")),
            ("body_m", self.body_m > self.head_m / 2 and self.body_px > self.head_px,
             "(the body ring) must reach beyond the head disc"),
        ]
        for name, ok, rule in rules:
            if not ok:
                raise ConfigError(
                    f"tracker.appearance.{name} {rule}; got {getattr(self, name)}."
                )

    def radii(self, px_per_m: float | None) -> tuple[float, float]:
        """(head disc radius, body ring outer radius) in pixels at this scale."""
        if px_per_m is None:
            return self.head_px, self.body_px
        return max(1.0, self.head_m / 2 * px_per_m), max(2.0, self.body_m * px_per_m)


def _offsets(head_r: float, body_r: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixel offsets (K, 2) of the sampling window and which of them are in the head disc."""
    n = int(np.ceil(body_r))
    dy, dx = np.mgrid[-n : n + 1, -n : n + 1]
    r = np.hypot(dx, dy).ravel()
    inside = r <= body_r
    off = np.stack([dx.ravel(), dy.ravel()], 1)[inside]
    return off, r[inside] <= head_r


def describe(
    frame_bgr: np.ndarray,
    points: np.ndarray,
    options: AppearanceOptions | None = None,
    px_per_m: float | None = None,
) -> np.ndarray:
    """Colour descriptors (N, 6) of the people at ``points`` (N, >= 2: x, y) in a BGR frame.

    Pixels outside the frame are left out of the means; a point whose window lies wholly
    outside gets NaN (it then matches on position alone).
    """
    opts = options or AppearanceOptions()
    frame = np.asarray(frame_bgr)
    if np.size(points) == 0:
        return np.zeros((0, DIMENSIONS))
    pts = np.atleast_2d(np.asarray(points, float))
    if frame.ndim != 3 or frame.shape[2] != 3:
        raise ConfigError(f"appearance needs a BGR (H, W, 3) frame; got shape {frame.shape}.")
    head_r, body_r = opts.radii(px_per_m)
    off, in_head = _offsets(head_r, body_r)
    h, w = frame.shape[:2]
    xs = np.rint(pts[:, 0:1]).astype(int) + off[None, :, 0]
    ys = np.rint(pts[:, 1:2]).astype(int) + off[None, :, 1]
    valid = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
    patch = frame[np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)]  # (N, K, 3)
    lab = cv2.cvtColor(patch.astype(np.uint8).reshape(1, -1, 3), cv2.COLOR_BGR2LAB)
    lab = lab.reshape(patch.shape).astype(float)
    lab[..., 0] *= 100.0 / 255.0  # OpenCV's 8-bit L*a*b*: L scaled to 0..255, a and b offset 128
    lab[..., 1:] -= 128.0
    out = np.empty((pts.shape[0], DIMENSIONS))
    for k, part in enumerate((in_head, ~in_head)):
        m = valid & part[None, :]
        n = m.sum(1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            out[:, 3 * k : 3 * k + 3] = (lab * m[..., None]).sum(1) / n
    return out


def appearance_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise distance of descriptors ``a`` and ``b`` (both (N, 6)): the mean of the head's
    and the body's L*a*b* distances; NaN where either is unknown."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    head = np.linalg.norm(a[:, :3] - b[:, :3], axis=1)
    body = np.linalg.norm(a[:, 3:] - b[:, 3:], axis=1)
    return (head + body) / 2.0
