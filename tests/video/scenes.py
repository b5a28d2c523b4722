"""Synthetic drone-video scenes with known tracks and an oracle detector, for the video tests.

A scene is a textured ground (random blurred noise) seen through a window that moves with the
camera, and people as dark dots at known image positions. The oracle detector returns the
true image positions (plus optional noise, dropped detections and false positives), with the
true person id of every row so that tests can check track identities.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass
class Scene:
    """Frames, oracle detections and the truth behind them."""

    frames: list[np.ndarray]
    detections: list[np.ndarray]
    truth_ids: list[np.ndarray]
    image_xy: np.ndarray
    size: tuple[int, int]

    def pairs(self, with_frames: bool = True) -> list[tuple[np.ndarray | None, np.ndarray]]:
        """(frame, detections) pairs, as VideoCounter.run takes them."""
        return [
            (f if with_frames else None, d)
            for f, d in zip(self.frames, self.detections, strict=True)
        ]


def texture(width: int, height: int, seed: int = 0) -> np.ndarray:
    """A grey ground texture with structure at several scales."""
    rng = np.random.default_rng(seed)
    noise = rng.random((height, width)).astype(np.float32)
    tex = 0.6 * cv2.GaussianBlur(noise, (0, 0), 2.0) + 0.4 * cv2.GaussianBlur(noise, (0, 0), 6.0)
    tex = (tex - tex.min()) / (tex.max() - tex.min())
    return (60 + 150 * tex).astype(np.uint8)


def visible(xy: np.ndarray, size: tuple[int, int], border: float = 2.0) -> np.ndarray:
    """Mask of positions inside the frame (with a small border)."""
    w, h = size
    return (
        np.isfinite(xy).all(axis=-1)
        & (xy[..., 0] >= border)
        & (xy[..., 0] <= w - 1 - border)
        & (xy[..., 1] >= border)
        & (xy[..., 1] <= h - 1 - border)
    )


def make_scene(
    image_xy: np.ndarray,
    size: tuple[int, int],
    offsets: np.ndarray | None = None,
    noise_px: float = 0.0,
    drop: set[tuple[int, int]] = frozenset(),
    false_positives: int = 0,
    seed: int = 0,
) -> Scene:
    """Render a scene from true image positions ``image_xy`` (T, P, 2), camera ``offsets`` (T, 2).

    ``offsets`` are integer positions of the frame's top-left corner on the ground texture (the
    people's ground motion must be consistent with them: ground = image + offset). ``drop``
    holds (frame, person) detections to leave out.
    """
    rng = np.random.default_rng(seed)
    n_frames = image_xy.shape[0]
    w, h = size
    offsets = (
        np.zeros((n_frames, 2), dtype=int) if offsets is None else np.asarray(offsets, dtype=int)
    )
    offsets = offsets - offsets.min(axis=0)
    span = offsets.max(axis=0)
    ground = texture(w + int(span[0]) + 1, h + int(span[1]) + 1, seed)
    frames, dets, ids = [], [], []
    for t in range(n_frames):
        ox, oy = offsets[t]
        img = cv2.cvtColor(ground[oy : oy + h, ox : ox + w], cv2.COLOR_GRAY2BGR)
        vis = visible(image_xy[t], size)
        for x, y in image_xy[t][vis]:
            cv2.circle(img, (round(x), round(y)), 2, (20, 20, 20), -1)
        frames.append(img)
        keep = [p for p in np.flatnonzero(vis) if (t, int(p)) not in drop]
        xy = (
            image_xy[t, keep] + rng.normal(0.0, noise_px, (len(keep), 2))
            if noise_px
            else image_xy[t, keep]
        )
        fp = np.stack(
            [rng.uniform(0, w, false_positives), rng.uniform(0, h, false_positives)], axis=1
        )
        det = np.concatenate([xy, fp]).reshape(-1, 2)
        conf = np.concatenate([np.full(len(keep), 0.9), np.full(false_positives, 0.4)])
        order = rng.permutation(len(det))
        dets.append(np.concatenate([det, conf[:, None]], axis=1)[order])
        ids.append(
            np.concatenate([np.asarray(keep, dtype=int), np.full(false_positives, -1)])[order]
        )
    return Scene(frames, dets, ids, image_xy, size)


def linear_positions(starts: np.ndarray, velocities: np.ndarray, n_frames: int) -> np.ndarray:
    """Image positions (T, P, 2) of people moving at constant image velocities."""
    t = np.arange(n_frames)[:, None, None]
    return np.asarray(starts, float)[None] + t * np.asarray(velocities, float)[None]


def truth_counts(image_xy: np.ndarray, size: tuple[int, int], line_y: float) -> dict[str, int]:
    """People that pass the line downwards / upwards at least once while visible."""
    vis = visible(image_xy, size)
    down = up = 0
    for p in range(image_xy.shape[1]):
        below = image_xy[vis[:, p], p, 1] >= line_y
        changes = np.diff(below.astype(int))
        down += int((changes > 0).any())
        up += int((changes < 0).any())
    return {"down": down, "up": up}
