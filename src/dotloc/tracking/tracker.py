"""Multi-object tracking of detected points across video frames (beyond the paper).

Each frame:

1. camera-motion compensation (optional): the frame-to-frame image motion of the background
   (:mod:`dotloc.tracking.camera_motion`) moves every track's state into the new frame's pixels;
2. prediction: constant velocity (``motion="constant_velocity"``) or none (``"static"``);
3. association: Hungarian assignment (``scipy.optimize.linear_sum_assignment``) on the
   distance between predicted tracks and detections, gated at ``max_distance`` pixels; the
   gate is ``gate_m`` metres instead when the frame's scale (``px_per_m``, from the altitude)
   is given (*altitude-aware gating*), and it widens by ``gate_growth`` per missed frame, so a
   person missed for a few frames is found again further from its coasted prediction. Only
   pairs within the gate are candidates; the assignment is solved per connected group of
   candidates (the same optimum as one dense Hungarian problem, and fast with a thousand
   people in a frame). ``assignment="min_cost"`` (default) charges the gate for leaving a
   track and a detection unmatched, so a pair is made only where it lowers the total cost;
   ``"max_pairs"`` makes as many pairs as it can, which in a
   dense crowd hands identities along a row of neighbours whenever one person walks out of
   its gate. With ``appearance`` (:class:`~dotloc.tracking.appearance.AppearanceOptions`) and a
   colour frame, the cost is distance / gate plus the weighted colour difference of head and
   clothes (*re-identification* of neighbours that pass each other). With ``cascade``, a
   track seen only once (no velocity yet) that found nothing in its gate searches
   ``new_gate_m`` metres, as far as a person walks between frames, and takes a detection only
   where the pair is unambiguous. With ``fresh_motion="coherent"`` a track seen once is
   predicted one step on, the step that explains the most of its neighbourhood
   (:mod:`dotloc.tracking.coherent_motion`: walkers in a group share their step, people who
   stand share none; steps up to ``step_m`` metres, or three gates without the altitude)
   instead of where it was; a track whose first match needed a guessed step
   is confirmed only by a third detection, or by two detections of at least
   ``guess_confidence``;
4. update: a matched track jumps to its detection and blends its velocity with the measured
   one (``velocity_smoothing``); an unmatched track coasts on its prediction and is deleted
   after more than ``max_missed`` consecutive misses; an unmatched detection starts a
   tentative track when its confidence reaches ``birth_confidence`` (*birth from the detector's
   confidence*: weaker detections only continue existing tracks), confirmed once it has been
   matched ``min_hits`` times in total.

The defaults are the original tracker with min-cost assignment (pixel gate, no growth, no
colours, every detection may start a track). Positions are always in the *current* frame's
pixel coordinates. ``update`` takes the frame as grey or BGR; colours need BGR.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.spatial import cKDTree

from dotloc.errors import ConfigError
from dotloc.tracking.appearance import AppearanceOptions, appearance_distance, describe
from dotloc.tracking.assignment import assign_pairs, unique_pairs
from dotloc.tracking.camera_motion import IDENTITY, FollowsCamera, apply_affine
from dotloc.tracking.coherent_motion import coherent_steps

Motion = Literal["constant_velocity", "static"]
Compensation = Literal["phase_correlation", "optical_flow", "ecc"] | None

ASSIGNMENTS = ("max_pairs", "min_cost")
FRESH_MOTIONS = ("zero", "coherent")
SUPPORT = 0.3  # coherent motion: a step counts within this fraction of the gate


@dataclass
class Track:
    """One tracked person. ``x``, ``y`` are in the current frame's pixels.

    ``missed`` counts consecutive frames without a detection (0 = seen in this frame, then
    ``detection_index`` is the row of that frame's detections); ``last_seen`` is the last
    detected position and ``history`` the last positions (coasting ones included), both moved
    along with the camera, for velocity and for drawing tails. ``guessed``: while seen once, the
    track was predicted by a coherent-motion step (not where it was); it stays set, so the
    track confirms with a third detection unless its detections reach ``guess_confidence``.
    ``min_confidence`` is its least confident detection.
    """

    id: int
    x: float
    y: float
    confidence: float
    # motion, in pixels per frame
    vx: float = 0.0
    vy: float = 0.0
    # how long it has lived
    hits: int = 1
    missed: int = 0
    age: int = 1
    confirmed: bool = False
    # this frame's detection (-1: coasting)
    detection_index: int = -1
    last_seen: tuple[float, float] = (0.0, 0.0)
    history: list[tuple[float, float]] = field(default_factory=list)
    descriptor: np.ndarray | None = None
    guessed: bool = False
    min_confidence: float = 1.0


class Tracker(FollowsCamera):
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
        gate_m: float | None = None,
        gate_growth: float = 0.0,
        birth_confidence: float | None = None,
        new_gate_m: float | None = None,
        cascade: bool = False,
        appearance: AppearanceOptions | Mapping[str, Any] | None = None,
        assignment: str = "min_cost",
        edge_confidence: float | None = None,
        edge_band_px: float = 8.0,
        fresh_motion: str = "zero",
        guess_confidence: float = 0.5,
        step_m: float | None = None,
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
        if gate_m is not None and gate_m <= 0:
            raise ConfigError(f"Tracker gate_m must be positive or null; got {gate_m}.")
        if new_gate_m is not None and new_gate_m <= 0:
            raise ConfigError(f"Tracker new_gate_m must be positive or null; got {new_gate_m}.")
        if gate_growth < 0:
            raise ConfigError(f"Tracker gate_growth must be >= 0; got {gate_growth}.")
        self.max_distance = float(max_distance)
        self.max_missed = int(max_missed)
        self.min_hits = int(min_hits)
        self.motion = motion
        self.compensate = compensate
        self.velocity_smoothing = float(velocity_smoothing)
        self.tail_length = int(tail_length)
        self.gate_m = None if gate_m is None else float(gate_m)
        self.gate_growth = float(gate_growth)
        self.new_gate_m = None if new_gate_m is None else float(new_gate_m)
        self.birth_confidence = None if birth_confidence is None else float(birth_confidence)
        self.cascade = bool(cascade)
        if assignment not in ASSIGNMENTS:
            raise ConfigError(
                f"tracker.assignment={assignment!r} is not known; choose one of {ASSIGNMENTS}."
            )
        self.assignment = assignment
        if edge_confidence is not None and not 0.0 <= edge_confidence <= 1.0:
            raise ConfigError(f"tracker.edge_confidence must lie in [0, 1]; got {edge_confidence}.")
        self.edge_confidence = None if edge_confidence is None else float(edge_confidence)
        self.edge_band_px = float(edge_band_px)
        if fresh_motion not in FRESH_MOTIONS:
            raise ConfigError(
                f"tracker.fresh_motion={fresh_motion!r} is not known; choose one of {FRESH_MOTIONS}."
            )
        self.fresh_motion = fresh_motion
        if not 0.0 <= guess_confidence <= 1.0:
            raise ConfigError(f"tracker.guess_confidence must lie in [0, 1]; got {guess_confidence}.")
        self.guess_confidence = float(guess_confidence)
        if step_m is not None and step_m <= 0:
            raise ConfigError(f"tracker.step_m must be positive or null; got {step_m}.")
        self.step_m = None if step_m is None else float(step_m)
        self._frame_size: tuple[int, int] | None = None
        self._band = self.edge_band_px
        if appearance is not None and not isinstance(appearance, AppearanceOptions):
            try:
                appearance = AppearanceOptions(**dict(appearance))
            except TypeError as err:
                raise ConfigError(f"tracker.appearance: {err}.") from None
        self.appearance: AppearanceOptions | None = appearance
        self._det_desc: np.ndarray | None = None
        self.px_per_m: float | None = None
        super().__init__(compensate, motion_max_side)
        self.tracks: list[Track] = []
        self.frame_index = -1
        self._next_id = 1

    def reset(self) -> None:
        """Drop every track and the remembered frame; ids continue to increase."""
        self.tracks = []
        self.frame_index = -1
        self.last_motion = IDENTITY.copy()
        if self.estimator is not None:
            self.estimator.reset()

    def _advance(
        self, det: np.ndarray, frame_gray: np.ndarray | None, px_per_m: float | None
    ) -> list[Track]:
        """One frame (see :meth:`FollowsCamera.update`); ``px_per_m``: ground pixels per metre
        in this frame (e.g. focal length / altitude), for the metric options; ``None`` keeps
        the last one given. All live tracks, tentative ones included, are in ``self.tracks``."""
        self.frame_index += 1
        if px_per_m is not None:
            if not (np.isfinite(px_per_m) and px_per_m > 0):
                raise ConfigError(f"px_per_m must be a positive number; got {px_per_m}.")
            self.px_per_m = float(px_per_m)
        self._det_desc = None
        if self.appearance is not None and frame_gray is not None and np.ndim(frame_gray) == 3:
            self._det_desc = describe(frame_gray, det, self.appearance, self.px_per_m)
        if frame_gray is not None:
            self._frame_size = (int(np.shape(frame_gray)[1]), int(np.shape(frame_gray)[0]))
        # people enter and leave at the edges: as far in as the camera moved, plus a margin
        self._band = self.edge_band_px + float(np.hypot(*self.last_motion[:, 2]))
        self._move_with_camera(self.last_motion)
        predicted = self._predict()
        if self.fresh_motion == "coherent":
            predicted = self._coherent(predicted, det)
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
        unmatched = np.ones(det.shape[0], bool)
        unmatched[cols] = False
        if self.birth_confidence is not None:
            unmatched &= det[:, 2] >= self.birth_confidence
        for c in np.nonzero(unmatched)[0].tolist():
            self.tracks.append(self._new_track(det[c], c))
        for track in self.tracks:
            track.history.append((track.x, track.y))
            if len(track.history) > self.tail_length:
                del track.history[: -self.tail_length]
        return [t for t in self.tracks if t.confirmed]

    @property
    def gate(self) -> float:
        """The association gate in pixels for a track seen in the last frame."""
        if self.gate_m is not None and self.px_per_m is not None:
            return self.gate_m * self.px_per_m
        return self.max_distance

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

    def _coherent(self, predicted: np.ndarray, det: np.ndarray) -> np.ndarray:
        """Predictions with a step from :mod:`dotloc.tracking.coherent_motion` for tracks seen once."""
        if not self.tracks or det.shape[0] == 0:
            return predicted
        fresh = np.array([t.hits == 1 and t.missed == 0 for t in self.tracks])
        if not fresh.any():
            return predicted
        known = np.array([t.hits >= 2 for t in self.tracks])
        velocity = np.array([(t.vx, t.vy) for t in self.tracks])
        if self.step_m is not None and self.px_per_m is not None:
            search = self.step_m * self.px_per_m
        else:
            search = 3.0 * self.gate
        out = predicted.copy()
        steps = coherent_steps(
            predicted[fresh], det[:, :2], predicted[known], velocity[known], search, SUPPORT * self.gate
        )
        out[fresh] += steps
        moved = np.hypot(steps[:, 0], steps[:, 1]) > SUPPORT * self.gate
        for i, guess in zip(np.nonzero(fresh)[0].tolist(), moved.tolist(), strict=True):
            self.tracks[i].guessed = guess  # a guessed step needs a third detection to confirm
        return out

    def _gates(self) -> tuple[np.ndarray, np.ndarray]:
        missed = np.array([t.missed for t in self.tracks], dtype=float)
        gates = self.gate * (1.0 + self.gate_growth * missed)
        fresh = np.array([t.hits == 1 for t in self.tracks])
        if self.new_gate_m is not None and self.px_per_m is not None:
            # a track seen once has no velocity yet: search as far as a person walks in a frame
            gates = np.where(fresh, np.maximum(gates, self.new_gate_m * self.px_per_m), gates)
        return gates, fresh

    def _associate(self, predicted: np.ndarray, det: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        empty = np.zeros(0, dtype=int)
        if predicted.shape[0] == 0 or det.shape[0] == 0:
            return empty, empty
        gates, fresh = self._gates()
        if not self.cascade:
            return self._match(predicted, det, gates, np.arange(len(gates)), np.arange(len(det)))
        # matching cascade: every track in its own gate (a track seen once, with no velocity
        # yet, in the gate of a standing person); then the tracks seen once that found nothing
        # look as far as a person walks in a frame (new_gate_m), but take a detection only
        # where the pair is unambiguous: the only candidate of each other
        near = np.where(fresh, self.gate, gates)
        r1, c1 = self._match(predicted, det, near, np.arange(len(gates)), np.arange(len(det)))
        left_t = np.setdiff1d(np.nonzero(fresh)[0], r1)
        left_d = np.setdiff1d(np.arange(len(det)), c1)
        r2, c2 = unique_pairs(predicted[left_t], det[left_d, :2], gates[left_t])
        r2, c2 = left_t[r2], left_d[c2]
        return np.concatenate([r1, r2]), np.concatenate([c1, c2])

    def _match(
        self,
        predicted: np.ndarray,
        det: np.ndarray,
        gates: np.ndarray,
        track_rows: np.ndarray,
        det_rows: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Assignment of tracks ``track_rows`` to detections ``det_rows`` within the gates."""
        empty = np.zeros(0, dtype=int)
        if track_rows.size == 0 or det_rows.size == 0:
            return empty, empty
        pred, points, gate = predicted[track_rows], det[det_rows, :2], gates[track_rows]
        pairs = cKDTree(pred).query_ball_point(points, r=float(gate.max()))
        cols = np.repeat(np.arange(len(points)), [len(p) for p in pairs])
        if cols.size == 0:
            return empty, empty
        rows = np.concatenate([np.asarray(p, dtype=int) for p in pairs if p])
        dist = np.hypot(*(pred[rows] - points[cols]).T)
        ok = dist <= gate[rows]
        rows, cols, cost = rows[ok], cols[ok], dist[ok]
        limit = gate  # min_cost: what leaving a track and a detection unmatched costs
        if self.appearance is not None and self._det_desc is not None and rows.size:
            # distance as a fraction of the gate, plus the weighted colour difference
            opts = self.appearance
            app = self._appearance_cost(track_rows[rows], det_rows[cols])
            cost = cost / gate[rows] + opts.weight * np.nan_to_num(app, nan=0.0)
            limit = np.full(len(gate), 1.0 + opts.weight * opts.unmatched_distance)
            if opts.max_distance is not None:
                keep = ~(app > opts.max_distance)
                rows, cols, cost = rows[keep], cols[keep], cost[keep]
        unmatched = limit if self.assignment == "min_cost" else None
        r, c = assign_pairs(rows, cols, cost, len(pred), len(points), unmatched)
        return track_rows[r], det_rows[c]

    def _appearance_cost(self, track_index: np.ndarray, det_index: np.ndarray) -> np.ndarray:
        """Colour distance of tracks and detections (NaN where a track has no descriptor)."""
        assert self._det_desc is not None
        nan = np.full(self._det_desc.shape[1], np.nan)
        known = np.stack([nan if t.descriptor is None else t.descriptor for t in self.tracks])
        return appearance_distance(known[track_index], self._det_desc[det_index])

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
        track.min_confidence = min(track.min_confidence, track.confidence)
        track.hits += 1
        track.missed = 0
        track.detection_index = index
        doubtful = track.guessed and track.min_confidence < self.guess_confidence
        needed = max(self.min_hits, 3) if doubtful else self.min_hits
        track.confirmed = track.confirmed or track.hits >= needed
        if self._det_desc is not None and self.appearance is not None:
            new = self._det_desc[index]
            if track.descriptor is None or not np.isfinite(track.descriptor).all():
                track.descriptor = new.copy()
            elif np.isfinite(new).all():
                k = self.appearance.momentum
                track.descriptor = k * track.descriptor + (1 - k) * new

    def _confirm_at_edge(self, det: np.ndarray) -> bool:
        """A confident detection in the edge band: a person who may be in view for one frame."""
        if self.edge_confidence is None or self._frame_size is None:
            return False
        w, h = self._frame_size
        x, y = float(det[0]), float(det[1])
        inside = min(x, w - x, y, h - y)
        return bool(det[2] >= self.edge_confidence and inside <= self._band)

    def _new_track(self, det: np.ndarray, index: int) -> Track:
        track = Track(
            id=self._next_id,
            x=float(det[0]),
            y=float(det[1]),
            confidence=float(det[2]),
            min_confidence=float(det[2]),
            detection_index=int(index),
            confirmed=self.min_hits <= 1 or self._confirm_at_edge(det),
            last_seen=(float(det[0]), float(det[1])),
            descriptor=None if self._det_desc is None else self._det_desc[index].copy(),
        )
        self._next_id += 1
        return track
