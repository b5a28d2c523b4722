"""Sub-pixel OpenCV drawing helpers (fixed point with 4 fractional bits, anti-aliased)."""

from __future__ import annotations

import math

import cv2
import numpy as np

SHIFT = 4
ONE = 1 << SHIFT


def fixed(value: float) -> int:
    """A coordinate or length in OpenCV's fixed-point form for ``shift=SHIFT``."""
    return round(value * ONE)


def quantise(values: np.ndarray) -> np.ndarray:
    """Round coordinates to the drawing grid (1/16 px), so a label is where its shape is drawn."""
    return np.round(np.asarray(values, np.float64) * ONE) / ONE


def circle(img: np.ndarray, centre, radius: float, colour, aa: bool = True) -> None:
    """Filled circle at a sub-pixel centre."""
    cv2.circle(
        img,
        (fixed(centre[0]), fixed(centre[1])),
        max(fixed(radius), 1),
        colour,
        -1,
        cv2.LINE_AA if aa else cv2.LINE_8,
        SHIFT,
    )


def ellipse(img: np.ndarray, centre, axes, angle_rad: float, colour, aa: bool = True) -> None:
    """Filled ellipse; ``axes`` are half-lengths, the first along ``angle_rad``."""
    cv2.ellipse(
        img,
        (fixed(centre[0]), fixed(centre[1])),
        (max(fixed(axes[0]), 1), max(fixed(axes[1]), 1)),
        math.degrees(angle_rad),
        0,
        360,
        colour,
        -1,
        cv2.LINE_AA if aa else cv2.LINE_8,
        SHIFT,
    )


def polygon(img: np.ndarray, points: np.ndarray, colour, aa: bool = True) -> None:
    """Filled polygon from float (N, 2) points."""
    pts = np.round(np.asarray(points, np.float64) * ONE).astype(np.int32).reshape(-1, 1, 2)
    cv2.fillPoly(img, [pts], colour, cv2.LINE_AA if aa else cv2.LINE_8, SHIFT)


def line(img: np.ndarray, p0, p1, thickness: float, colour, aa: bool = True) -> None:
    """A straight stroke of about ``thickness`` pixels (drawn as a polygon for sub-pixel widths)."""
    p0, p1 = np.asarray(p0, np.float64), np.asarray(p1, np.float64)
    d = p1 - p0
    n = np.hypot(*d)
    if n < 1e-9:
        return
    normal = np.array([-d[1], d[0]]) / n * (thickness / 2.0)
    polygon(img, np.stack([p0 + normal, p1 + normal, p1 - normal, p0 - normal]), colour, aa)


def rectangle(centre, length: float, width: float, angle_rad: float) -> np.ndarray:
    """Corners (4, 2) of a rotated rectangle, ``length`` along ``angle_rad``."""
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    a = np.array([c, s]) * (length / 2.0)
    b = np.array([-s, c]) * (width / 2.0)
    p = np.asarray(centre, np.float64)
    return np.stack([p + a + b, p + a - b, p - a - b, p - a + b])


def colour_tuple(rgb) -> tuple[int, int, int]:
    """A colour as a tuple of Python ints in 0..255 (what OpenCV drawing wants)."""
    return tuple(min(max(round(float(v)), 0), 255) for v in rgb)
