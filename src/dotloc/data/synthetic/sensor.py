"""The camera sensor and optics: exposure and colour changes, haze, vignetting, blur, noise.

A style is drawn once per sequence (how that flight's footage looks) and jittered a little per
frame (auto-exposure and white balance drift). Each stage can be switched off by the config
(``photometric``, ``blur``, ``noise``), e.g. to test that a label sits on a drawn head.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class SensorStyle:
    """Per-sequence look of the footage."""

    gain: float
    white_balance: tuple[float, float, float]
    gamma: float
    contrast: float
    saturation: float
    haze: float
    haze_colour: tuple[float, float, float]
    vignette: float
    blur_sigma: float
    motion_blur_p: float
    shot_noise: float
    read_noise: float


def sample_style(rng: np.random.Generator) -> SensorStyle:
    """Draw a sequence's look: dull to bright, warm to cool, crisp to soft, clean to noisy."""
    return SensorStyle(
        gain=float(rng.uniform(0.75, 1.3)),
        white_balance=tuple(float(v) for v in np.exp(rng.normal(0, 0.06, 3))),
        gamma=float(rng.uniform(0.8, 1.25)),
        contrast=float(rng.uniform(0.8, 1.2)),
        saturation=float(rng.uniform(0.7, 1.25)),
        haze=float(rng.uniform(0.0, 0.15)),
        haze_colour=tuple(float(v) for v in rng.uniform(170, 215) * np.array([0.97, 1.0, 1.05])),
        vignette=float(rng.uniform(0.0, 0.25)),
        blur_sigma=float(rng.uniform(0.3, 1.0)),
        motion_blur_p=float(rng.uniform(0.0, 0.3)),
        shot_noise=float(rng.uniform(0.02, 0.2)),
        read_noise=float(rng.uniform(0.8, 3.0)),
    )


def _motion_kernel(length: float, angle: float) -> np.ndarray:
    size = math.ceil(length) * 2 + 1
    kernel = np.zeros((size, size), np.float32)
    c = size // 2
    d = np.array([math.cos(angle), math.sin(angle)]) * length / 2
    cv2.line(
        kernel,
        (round((c - d[0]) * 16), round((c - d[1]) * 16)),
        (round((c + d[0]) * 16), round((c + d[1]) * 16)),
        1.0,
        1,
        cv2.LINE_AA,
        4,
    )
    return kernel / kernel.sum()


def apply_sensor(
    image: np.ndarray,
    style: SensorStyle,
    rng: np.random.Generator,
    photometric: bool = True,
    blur: bool = True,
    noise: bool = True,
) -> np.ndarray:
    """Turn a clean rendered frame (H, W, 3 uint8 RGB) into camera footage (uint8 RGB)."""
    jitter = rng.normal(0, 1, 8)  # always drawn, so switching stages off leaves the rest equal
    motion = rng.random() < style.motion_blur_p
    motion_length, motion_angle = rng.uniform(1.5, 4.0), rng.uniform(0, math.pi)
    x = image
    if blur:
        x = cv2.GaussianBlur(x, (0, 0), style.blur_sigma * (1 + 0.1 * jitter[0]))
        if motion:
            x = cv2.filter2D(x, -1, _motion_kernel(motion_length, motion_angle))
    if photometric:
        # gain, white balance, gamma and contrast are per-channel curves: one lookup table
        gain = style.gain * math.exp(0.04 * jitter[1])
        wb = np.array(style.white_balance) * np.exp(0.01 * jitter[2:5])
        levels = np.arange(256, dtype=np.float64)[:, None]
        curve = 255.0 * (np.clip(levels * gain * wb, 0, 255) / 255.0) ** style.gamma
        curve = (curve - 128.0) * style.contrast + 128.0
        x = cv2.LUT(x, np.clip(np.rint(curve), 0, 255).astype(np.uint8).reshape(256, 1, 3)).astype(
            np.float32
        )
        grey = x.mean(axis=2, keepdims=True)
        x = grey + style.saturation * (x - grey)
        haze = float(np.clip(style.haze + 0.01 * jitter[5], 0, 0.3))
        x = x * (1 - haze) + haze * np.array(style.haze_colour, np.float32)
        if style.vignette > 0:
            h, w = x.shape[:2]
            yy = (np.arange(h, dtype=np.float32) - (h - 1) / 2) / (h / 2)
            xx = (np.arange(w, dtype=np.float32) - (w - 1) / 2) / (w / 2)
            r2 = (xx[None, :] ** 2 + yy[:, None] ** 2) / 2
            x = x * (1 - style.vignette * r2)[..., None]
    else:
        x = x.astype(np.float32)
    if noise:
        sigma = np.sqrt(style.shot_noise * np.clip(x, 0, 255) + style.read_noise**2)
        x = x + sigma * rng.standard_normal(x.shape, dtype=np.float32)
    return np.clip(np.rint(x), 0, 255).astype(np.uint8)
