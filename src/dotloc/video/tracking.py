"""Multi-object tracking of detected points across video frames (beyond the paper).

Each frame:

1. camera-motion compensation (optional): the frame-to-frame image motion of the background
   (:mod:`dotloc.video.camera_motion`) moves every track's state into the new frame's pixels;
2. prediction: constant velocity (``motion="constant_velocity"``) or none (``"static"``);
3. association: Hungarian assignment (``scipy.optimize.linear_sum_assignment``) on the
   distance between predicted tracks and detections, gated at ``max_distance`` pixels;
4. update: a matched track jumps to its detection and blends its velocity with the measured
   one (``velocity_smoothing``); an unmatched track coasts on its prediction and is deleted
   after more than ``max_missed`` consecutive misses; an unmatched detection starts a
   tentative track, confirmed once it has been matched ``min_hits`` times in total.

Positions are always in the *current* frame's pixel coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

from dotloc.errors import ConfigError
from dotloc.video.camera_motion import IDENTITY, CameraMotionEstimator, apply_affine

Motion = Literal["constant_velocity", "static"]
Compensation = Literal["phase_correlation", "optical_flow"] | None

_FORBIDDEN = 1e9


@dataclass
class Track:
    """One tracked person. ``x``, ``y`` are in the current frame's pixels.

    ``missed`` counts consecutive frames without a detection (0 = seen in this frame, then
    ``detection_index`` is the row of that frame's detections); ``last_seen`` is the last
    detected position and ``history`` the last positions (coasting ones included), both moved
    along with the camera, for velocity and for drawing tails.
    """

    id: int
    x: float
    y: float
    confidence: float
    vx: float = 0.0
    vy: float = 0.0
    hits: int = 1
    missed: int = 0
    age: int = 1
    confirmed: bool = False
    detection_index: int = -1
    last_seen: tuple[float, float] = (0.0, 0.0)
    history: list[tuple[float, float]] = field(default_factory=list)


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


class Tracker:
    """Track points across frames; see the module docstring for the algorithm."""

    def __init__(
        self,
        max_distance: float = 20.0,
        max_missed: int = 3,
        min_hits: int = 2,
        motion: Motion = "constant_velocity",
        compensate: Compensation = "phase_correlation",
        velocity_smoothing: float = 0.5,
        tail_length: int = 30,
        motion_max_side: int = 1024,
    ) -> None:
        if max_distance <= 0:
            raise ConfigError(f"Tracker max_distance must be positive; got {max_distance}.")
        if max_missed < 0 or min_hits < 1:
            raise ConfigError(
                f"Tracker needs max_missed >= 0 and min_hits >= 1; got {max_missed}, {min_hits}."
            )
        if motion not in ("constant_velocity", "static"):
            raise ConfigError(
                f"Unknown tracker motion {motion!r}; choose 'constant_velocity' or 'static'."
            )
        if not 0.0 < velocity_smoothing <= 1.0:
            raise ConfigError(f"velocity_smoothing must lie in (0, 1]; got {velocity_smoothing}.")
        self.max_distance = float(max_distance)
        self.max_missed = int(max_missed)
        self.min_hits = int(min_hits)
        self.motion = motion
        self.compensate = compensate
        self.velocity_smoothing = float(velocity_smoothing)
        self.tail_length = int(tail_length)
        self.estimator = CameraMotionEstimator(compensate, motion_max_side) if compensate else None
        self.tracks: list[Track] = []
        self.last_motion = IDENTITY.copy()
        self.frame_index = -1
        self._next_id = 1

    def reset(self) -> None:
        """Drop every track and the remembered frame; ids continue to increase."""
        self.tracks = []
        self.frame_index = -1
        self.last_motion = IDENTITY.copy()
        if self.estimator is not None:
            self.estimator.reset()

    @property
    def motion_failures(self) -> int:
        """Frames whose camera motion could not be estimated (identity used instead)."""
        return 0 if self.estimator is None else self.estimator.failures

    def update(
        self, detections: np.ndarray | None, frame_gray: np.ndarray | None = None
    ) -> list[Track]:
        """Advance one frame with its detections (N, 3); returns the confirmed live tracks.

        ``frame_gray`` (grey or BGR) is needed for camera-motion compensation; without it the
        camera is taken as still for this frame. All live tracks, tentative ones included,
        are in ``self.tracks``.
        """
        self.frame_index += 1
        det = as_detections(detections)
        self.last_motion = IDENTITY.copy()
        if self.estimator is not None and frame_gray is not None:
            self.last_motion = self.estimator(frame_gray).matrix
        elif self.estimator is not None:
            self.estimator.reset()  # never compare the next frame with a stale one
        self._move_with_camera(self.last_motion)
        predicted = self._predict()
        rows, cols = self._associate(predicted, det)
        matched_tracks = set(rows.tolist())
        for r, c in zip(rows, cols, strict=True):
            self._correct(self.tracks[r], det[c], int(c))
        for i, track in enumerate(self.tracks):
            if i not in matched_tracks:
                track.x, track.y = predicted[i]
                track.missed += 1
                track.detection_index = -1
            track.age += 1
        self.tracks = [t for t in self.tracks if t.missed <= self.max_missed]
        for c in sorted(set(range(det.shape[0])) - set(cols.tolist())):
            self.tracks.append(self._new_track(det[c], c))
        for track in self.tracks:
            track.history.append((track.x, track.y))
            del track.history[: -self.tail_length]
        return [t for t in self.tracks if t.confirmed]

    def _move_with_camera(self, matrix: np.ndarray) -> None:
        if np.allclose(matrix, IDENTITY) or not self.tracks:
            return
        pos = apply_affine(matrix, [(t.x, t.y) for t in self.tracks]).tolist()
        seen = apply_affine(matrix, [t.last_seen for t in self.tracks]).tolist()
        vel = (np.array([(t.vx, t.vy) for t in self.tracks]) @ matrix[:, :2].T).tolist()
        for t, p, s, v in zip(self.tracks, pos, seen, vel, strict=True):
            (t.x, t.y), t.last_seen, (t.vx, t.vy) = p, tuple(s), v
            if t.history:
                t.history = [tuple(h) for h in apply_affine(matrix, t.history).tolist()]

    def _predict(self) -> np.ndarray:
        if not self.tracks:
            return np.zeros((0, 2))
        pos = np.array([(t.x, t.y) for t in self.tracks])
        if self.motion == "constant_velocity":
            pos = pos + np.array([(t.vx, t.vy) for t in self.tracks])
        return pos

    def _associate(self, predicted: np.ndarray, det: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        empty = np.zeros(0, dtype=int)
        if predicted.shape[0] == 0 or det.shape[0] == 0:
            return empty, empty
        dist = cdist(predicted, det[:, :2])
        cost = np.where(dist <= self.max_distance, dist, _FORBIDDEN)
        rows, cols = linear_sum_assignment(cost)
        keep = dist[rows, cols] <= self.max_distance
        return rows[keep], cols[keep]

    def _correct(self, track: Track, det: np.ndarray, index: int) -> None:
        gap = track.missed + 1
        measured = (det[:2] - np.asarray(track.last_seen)) / gap
        if track.hits == 1:
            track.vx, track.vy = measured
        else:
            s = self.velocity_smoothing
            track.vx = (1 - s) * track.vx + s * measured[0]
            track.vy = (1 - s) * track.vy + s * measured[1]
        if self.motion == "static":
            track.vx = track.vy = 0.0
        track.x, track.y = float(det[0]), float(det[1])
        track.last_seen = (track.x, track.y)
        track.confidence = float(det[2])
        track.hits += 1
        track.missed = 0
        track.detection_index = index
        track.confirmed = track.confirmed or track.hits >= self.min_hits

    def _new_track(self, det: np.ndarray, index: int) -> Track:
        track = Track(
            id=self._next_id,
            x=float(det[0]),
            y=float(det[1]),
            confidence=float(det[2]),
            detection_index=int(index),
            confirmed=self.min_hits <= 1,
            last_seen=(float(det[0]), float(det[1])),
        )
        self._next_id += 1
        return track
