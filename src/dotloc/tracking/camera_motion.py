"""Global image motion between consecutive frames (the drone's own motion).

Each estimator returns a 2x3 affine matrix ``A`` that maps a point's pixel position in the
previous frame to where the same ground point appears in the current one:
``p_cur = A[:, :2] @ p_prev + A[:, 2]``.

* ``"phase_correlation"``: a translation from ``cv2.phaseCorrelate`` (Hann-windowed) of the two
  grey frames. Fast and robust for a drone flying at constant height and heading.
* ``"optical_flow"``: a similarity (rotation, uniform scale, translation) fitted with RANSAC by
  ``cv2.estimateAffinePartial2D`` to corners tracked with pyramidal Lucas-Kanade flow. Handles
  yaw and altitude changes; moving people are outliers to the fit.
* ``"ecc"``: phase correlation's translation refined to a rotation + translation by
  ``cv2.findTransformECC`` (Euclidean motion, the frames lightly blurred), started from phase
  correlation and from the previous frame's motion (a drone flies and turns smoothly), the
  better-correlating result kept. A drone that yaws while it flies turns the view by a degree
  or more per frame at 1 fps, which moves points at the frame's edge by several pixels that a
  translation cannot follow; on the synthetic flights the median residual of people who stand
  falls from 2-3 px (phase correlation) to about 1 px. A refinement that does not converge or
  moves the frame centre more than ``max_refine_px`` from its start is discarded.

Frames are downscaled to at most ``max_side`` pixels first (the estimate is rescaled), which
keeps 4K video cheap. When an estimate cannot be made (a textureless frame, too few tracked
corners) the identity is returned and ``ok`` is False, so the caller can count failures.
"""

from __future__ import annotations

from typing import Any, Literal, NamedTuple

import cv2
import numpy as np

from dotloc.errors import ConfigError
from dotloc.video.detections import as_detections

Method = Literal["phase_correlation", "optical_flow", "ecc"]
METHODS = ("phase_correlation", "optical_flow", "ecc")
IDENTITY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


class Motion(NamedTuple):
    """An estimated frame-to-frame motion: the 2x3 matrix and whether it could be estimated."""

    matrix: np.ndarray
    ok: bool


def _failed() -> Motion:
    """No estimate: the identity, marked as failed."""
    return Motion(IDENTITY.copy(), False)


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


def _gray_pair(
    prev: np.ndarray, cur: np.ndarray, max_side: int
) -> tuple[np.ndarray, np.ndarray, float]:
    """Both frames grey and downscaled to ``max_side``, and the scale; they must match in size."""
    a, scale = _downscale(to_gray(prev), max_side)
    b, _ = _downscale(to_gray(cur), max_side)
    if a.shape != b.shape:
        raise ConfigError(f"Frames differ in size: {prev.shape} then {cur.shape}.")
    return a, b, scale


def _as_uint8(gray: np.ndarray) -> np.ndarray:
    """``gray`` as uint8 (other types stretched to 0..255), as Lucas-Kanade flow needs."""
    if gray.dtype == np.uint8:
        return gray
    return cv2.normalize(gray, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)


def _rescale(matrix: np.ndarray, scale: float) -> np.ndarray:
    out = matrix.astype(float).copy()
    out[:, 2] /= scale
    return out


def phase_correlation(
    prev: np.ndarray, cur: np.ndarray, max_side: int = 1024, min_response: float = 0.05
) -> Motion:
    """Translation of ``cur`` relative to ``prev`` by phase correlation."""
    a, b, scale = _gray_pair(prev, cur, max_side)
    a = a.astype(np.float32)
    b = b.astype(np.float32)
    if a.std() < 1e-6 or b.std() < 1e-6:
        return _failed()
    window = cv2.createHanningWindow((a.shape[1], a.shape[0]), cv2.CV_32F)
    (dx, dy), response = cv2.phaseCorrelate(a - a.mean(), b - b.mean(), window)
    if not np.isfinite([dx, dy]).all() or response < min_response:
        return _failed()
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
    a, b, scale = _gray_pair(prev, cur, max_side)
    a8, b8 = _as_uint8(a), _as_uint8(b)
    corners = cv2.goodFeaturesToTrack(a8, maxCorners=max_corners, qualityLevel=0.01, minDistance=7)
    if corners is None or len(corners) < min_inliers:
        return _failed()
    moved, status, _ = cv2.calcOpticalFlowPyrLK(a8, b8, corners, None, winSize=(21, 21), maxLevel=3)
    good = status.ravel() == 1
    if good.sum() < min_inliers:
        return _failed()
    matrix, inliers = cv2.estimateAffinePartial2D(
        corners[good], moved[good], method=cv2.RANSAC, ransacReprojThreshold=ransac_threshold
    )
    if matrix is None or inliers is None or int(inliers.sum()) < min_inliers:
        return _failed()
    return Motion(_rescale(matrix, scale), True)


def ecc(
    prev: np.ndarray,
    cur: np.ndarray,
    max_side: int = 1024,
    max_refine_px: float = 20.0,
    iterations: int = 50,
    prior: np.ndarray | None = None,
) -> Motion:
    """Rotation + translation of ``cur`` relative to ``prev``: phase correlation refined by ECC.

    With ``prior`` (e.g. the previous frame's motion: a drone flies and turns smoothly), ECC
    also starts from it, and the start that correlates better wins; this recovers the frames
    where phase correlation is far off (a fast turn over a repetitive scene). Without either
    start ECC starts from the identity; ``ok`` is False when no start converged.
    """
    start = phase_correlation(prev, cur, max_side=max_side)
    a, b, scale = _gray_pair(prev, cur, max_side)
    a = cv2.GaussianBlur(a.astype(np.float32), (5, 5), 1.0)
    b = cv2.GaussianBlur(b.astype(np.float32), (5, 5), 1.0)
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, iterations, 1e-4)
    centre = np.array([a.shape[1], a.shape[0]], float) / (2.0 * scale)
    starts = [start.matrix] if start.ok else []
    if prior is not None and np.isfinite(prior).all():
        starts.append(np.asarray(prior, float))
    if not starts:  # phase correlation found no peak: ECC from a still camera
        starts.append(IDENTITY.copy())
    best, best_cc = start, -np.inf
    for init in starts:
        warp = init.astype(np.float32).copy()
        warp[:, 2] *= scale
        try:  # warp maps a point of prev to where cur shows it: cur(warp(x)) ~ prev(x)
            cc, warp = cv2.findTransformECC(a, b, warp, cv2.MOTION_EUCLIDEAN, criteria, None, 5)
        except cv2.error:  # did not converge from this start
            continue
        refined = _rescale(warp.astype(float), scale)
        moved = np.linalg.norm(apply_affine(refined, centre) - apply_affine(init, centre))
        if np.isfinite(refined).all() and moved <= max_refine_px and cc > best_cc:
            best, best_cc = Motion(refined, True), cc
    return best


ESTIMATORS = {"phase_correlation": phase_correlation, "optical_flow": optical_flow, "ecc": ecc}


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
        self._last: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the previous frame."""
        self._prev = None
        self._last = None

    def __call__(self, frame: np.ndarray) -> Motion:
        """Motion from the previous frame to ``frame``; remembers ``frame`` for the next call."""
        gray = to_gray(frame)
        prev, self._prev = self._prev, gray
        if prev is None:
            return Motion(IDENTITY.copy(), True)
        if self.method == "ecc":
            motion = ecc(prev, gray, max_side=self.max_side, prior=self._last)
        else:
            motion = ESTIMATORS[self.method](prev, gray, max_side=self.max_side)
        self._last = motion.matrix if motion.ok else None
        self.failures += int(not motion.ok)
        return motion


def frame_motion(estimator: CameraMotionEstimator | None, frame: np.ndarray | None) -> np.ndarray:
    """The camera's 2x3 motion into ``frame`` (identity without an estimator or a frame).

    Without a frame the estimator forgets its previous one, so that the next frame is never
    compared with a stale one. Every tracker's update starts with this.
    """
    if estimator is None:
        return IDENTITY.copy()
    if frame is None:
        estimator.reset()
        return IDENTITY.copy()
    return estimator(frame).matrix


class FollowsCamera:
    """What every tracker shares: the camera-motion estimator (``compensate``: a method of
    :data:`METHODS` or ``None``), the last frame-to-frame motion, the count of failures, and
    :meth:`update`, which follows the camera into each frame before the tracker's own step
    (``_advance(detections, frame, px_per_m)``, given by each tracker)."""

    def __init__(self, compensate: Method | None, motion_max_side: int = 1024) -> None:
        self.estimator = CameraMotionEstimator(compensate, motion_max_side) if compensate else None
        self.last_motion = IDENTITY.copy()

    @property
    def motion_failures(self) -> int:
        """Frames whose camera motion could not be estimated (identity used instead)."""
        return 0 if self.estimator is None else self.estimator.failures

    def update(
        self,
        detections: np.ndarray | None,
        frame_gray: np.ndarray | None = None,
        px_per_m: float | None = None,
    ) -> list[Any]:
        """Advance one frame with its detections (N, 3); returns the confirmed live tracks.

        ``frame_gray`` (grey or BGR) is needed for camera-motion compensation; without it the
        camera is taken as still for this frame. The motion into the frame
        (:func:`frame_motion`) becomes ``last_motion`` before the tracker's own step
        (``_advance``) runs on the detections.
        """
        det = as_detections(detections)
        self.last_motion = frame_motion(self.estimator, frame_gray)
        return self._advance(det, frame_gray, px_per_m)

    def _advance(
        self, det: np.ndarray, frame_gray: np.ndarray | None, px_per_m: float | None
    ) -> list[Any]:
        raise NotImplementedError


def as_homogeneous(matrix: np.ndarray) -> np.ndarray:
    """A 2x3 affine matrix as its 3x3 homogeneous form (for composing and inverting motions)."""
    return np.vstack([np.asarray(matrix, float).reshape(2, 3), [0.0, 0.0, 1.0]])


def apply_affine(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 2) moved by a 2x3 affine matrix."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    return pts @ matrix[:, :2].T + matrix[:, 2]
