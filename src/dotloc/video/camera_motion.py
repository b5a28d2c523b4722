"""Global image motion between consecutive frames (the drone's own motion).

Both estimators return a 2x3 affine matrix ``A`` that maps a point's pixel position in the
previous frame to where the same ground point appears in the current one:
``p_cur = A[:, :2] @ p_prev + A[:, 2]``.

* ``"phase_correlation"``: a translation from ``cv2.phaseCorrelate`` (Hann-windowed) of the two
  grey frames. Fast and robust for a drone flying at constant height and heading.
* ``"optical_flow"``: a similarity (rotation, uniform scale, translation) fitted with RANSAC by
  ``cv2.estimateAffinePartial2D`` to corners tracked with pyramidal Lucas-Kanade flow. Handles
  yaw and altitude changes; moving people are outliers to the fit.

Frames are downscaled to at most ``max_side`` pixels first (the estimate is rescaled), which
keeps 4K video cheap. When an estimate cannot be made (a textureless frame, too few tracked
corners) the identity is returned and ``ok`` is False, so the caller can count failures.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import cv2
import numpy as np

from dotloc.errors import ConfigError

Method = Literal["phase_correlation", "optical_flow"]
METHODS = ("phase_correlation", "optical_flow")
IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


class Motion(NamedTuple):
    """An estimated frame-to-frame motion: the 2x3 matrix and whether it could be estimated."""

    matrix: np.ndarray
    ok: bool


def to_gray(frame: np.ndarray) -> np.ndarray:
    """A single-channel uint8 or float image from a grey or BGR(A) frame."""
    frame = np.asarray(frame)
    if frame.ndim == 2:
        return frame
    if frame.ndim == 3 and frame.shape[2] == 1:
        return frame[:, :, 0]
    if frame.ndim == 3 and frame.shape[2] in (3, 4):
        code = cv2.COLOR_BGR2GRAY if frame.shape[2] == 3 else cv2.COLOR_BGRA2GRAY
        return cv2.cvtColor(frame, code)
    raise ConfigError(f"Expected a grey (H, W) or BGR (H, W, 3) frame; got shape {frame.shape}.")


def _downscale(gray: np.ndarray, max_side: int) -> tuple[np.ndarray, float]:
    h, w = gray.shape[:2]
    scale = min(1.0, max_side / max(h, w))
    if scale < 1.0:
        gray = cv2.resize(
            gray, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA
        )
    return gray, scale


def _rescale(matrix: np.ndarray, scale: float) -> np.ndarray:
    out = matrix.astype(float).copy()
    out[:, 2] /= scale
    return out


def phase_correlation(
    prev: np.ndarray, cur: np.ndarray, max_side: int = 1024, min_response: float = 0.05
) -> Motion:
    """Translation of ``cur`` relative to ``prev`` by phase correlation."""
    a, scale = _downscale(to_gray(prev), max_side)
    b, _ = _downscale(to_gray(cur), max_side)
    if a.shape != b.shape:
        raise ConfigError(f"Frames differ in size: {prev.shape} then {cur.shape}.")
    a = a.astype(np.float32)
    b = b.astype(np.float32)
    if a.std() < 1e-6 or b.std() < 1e-6:
        return Motion(IDENTITY.copy(), False)
    window = cv2.createHanningWindow((a.shape[1], a.shape[0]), cv2.CV_32F)
    (dx, dy), response = cv2.phaseCorrelate(a - a.mean(), b - b.mean(), window)
    if not np.isfinite([dx, dy]).all() or response < min_response:
        return Motion(IDENTITY.copy(), False)
    return Motion(_rescale(np.array([[1.0, 0.0, dx], [0.0, 1.0, dy]]), scale), True)


def optical_flow(
    prev: np.ndarray,
    cur: np.ndarray,
    max_side: int = 1024,
    max_corners: int = 500,
    min_inliers: int = 8,
    ransac_threshold: float = 2.0,
) -> Motion:
    """Similarity transform from ``prev`` to ``cur`` fitted to Lucas-Kanade tracked corners."""
    a, scale = _downscale(to_gray(prev), max_side)
    b, _ = _downscale(to_gray(cur), max_side)
    if a.shape != b.shape:
        raise ConfigError(f"Frames differ in size: {prev.shape} then {cur.shape}.")
    a8 = (
        cv2.normalize(a, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
        if a.dtype != np.uint8
        else a
    )
    b8 = (
        cv2.normalize(b, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
        if b.dtype != np.uint8
        else b
    )
    corners = cv2.goodFeaturesToTrack(a8, maxCorners=max_corners, qualityLevel=0.01, minDistance=7)
    if corners is None or len(corners) < min_inliers:
        return Motion(IDENTITY.copy(), False)
    moved, status, _ = cv2.calcOpticalFlowPyrLK(a8, b8, corners, None, winSize=(21, 21), maxLevel=3)
    good = status.ravel() == 1
    if good.sum() < min_inliers:
        return Motion(IDENTITY.copy(), False)
    matrix, inliers = cv2.estimateAffinePartial2D(
        corners[good], moved[good], method=cv2.RANSAC, ransacReprojThreshold=ransac_threshold
    )
    if matrix is None or inliers is None or int(inliers.sum()) < min_inliers:
        return Motion(IDENTITY.copy(), False)
    return Motion(_rescale(matrix, scale), True)


class CameraMotionEstimator:
    """Keeps the previous frame and returns the motion to each new one (identity for the first)."""

    def __init__(self, method: Method = "phase_correlation", max_side: int = 1024) -> None:
        if method not in METHODS:
            raise ConfigError(
                f"Unknown camera-motion method {method!r}; choose one of {METHODS} or None."
            )
        self.method = method
        self.max_side = max_side
        self.failures = 0
        self._prev: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the previous frame."""
        self._prev = None

    def __call__(self, frame: np.ndarray) -> Motion:
        """Motion from the previous frame to ``frame``; remembers ``frame`` for the next call."""
        gray = to_gray(frame)
        prev, self._prev = self._prev, gray
        if prev is None:
            return Motion(IDENTITY.copy(), True)
        estimate = phase_correlation if self.method == "phase_correlation" else optical_flow
        motion = estimate(prev, gray, max_side=self.max_side)
        self.failures += int(not motion.ok)
        return motion


def apply_affine(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 2) moved by a 2x3 affine matrix."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return pts @ matrix[:, :2].T + matrix[:, 2]
