"""Tracker choice (``conf/tracker/*.yaml``): dotloc's tracker, or norfair's for comparison.

Both give the interface :class:`~dotloc.tracking.video_counter.VideoCounter` and
:func:`~dotloc.tracking.run.track_sequence` use: ``update(detections, frame_gray, px_per_m)``,
``tracks`` (live :class:`~dotloc.tracking.tracker.Track` objects, tentative ones included),
``last_motion`` (the frame-to-frame camera motion of the last update) and ``motion_failures``.

* ``name: dotloc``: :class:`dotloc.tracking.tracker.Tracker` with the config's options.
* ``name: norfair``: `norfair <https://github.com/tryolabs/norfair>`_'s Kalman tracker on point
  detections (``mean_euclidean`` distance). Camera motion is compensated the same way for both
  (dotloc's estimator, :class:`~dotloc.tracking.camera_motion.FollowsCamera`): norfair tracks
  in the first frame's coordinates and its estimates are
  mapped back into each frame. norfair is optional (its releases pin ``rich<13`` or
  ``numpy<2``, against dotloc's own requirements): ``pip install norfair --no-deps filterpy``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from dotloc.errors import ConfigError
from dotloc.tracking.camera_motion import FollowsCamera, apply_affine, as_homogeneous
from dotloc.tracking.stitching import StitchOptions
from dotloc.tracking.tracker import Track, Tracker

TRACKERS = ("dotloc", "norfair")


def stitch_options(options: Mapping[str, Any]) -> StitchOptions | None:
    """The ``stitch`` node of a ``tracker`` config as :class:`StitchOptions`; ``None`` when it
    is off (``stitch.enabled: false`` or no node)."""
    stitch = dict(options.get("stitch") or {})
    if not bool(stitch.pop("enabled", False)):
        return None
    try:
        return StitchOptions(**stitch)
    except TypeError as err:
        raise ConfigError(f"tracker.stitch: {err}; see conf/tracker/dotloc_plus.yaml.") from None


def build_tracker(options: Mapping[str, Any]) -> Any:
    """A tracker from a ``tracker`` config node (``name`` plus that tracker's options)."""
    opts = dict(options)
    name = opts.pop("name", "dotloc")
    for key in ("stitch", "description"):
        opts.pop(key, None)
    if name == "dotloc":
        try:
            return Tracker(**opts)
        except TypeError as err:
            raise ConfigError(f"tracker (dotloc): {err}; see conf/tracker/dotloc.yaml.") from None
    if name == "norfair":
        return NorfairTracker(**opts)
    raise ConfigError(f"tracker.name={name!r} is not known; choose one of {TRACKERS}.")


class NorfairTracker(FollowsCamera):
    """norfair's tracker behind dotloc's tracker interface (see the module docs)."""

    def __init__(
        self,
        distance_threshold: float = 20.0,
        hit_counter_max: int = 4,
        initialization_delay: int = 1,
        compensate: str | None = "phase_correlation",
        motion_max_side: int = 1024,
        tail_length: int = 30,
    ) -> None:
        try:
            import norfair
        except ImportError as err:
            raise ConfigError(
                "tracker=norfair needs norfair: pip install norfair (see "
                f"dotloc.tracking.trackers for the version notes) ({err})."
            ) from None
        if distance_threshold <= 0:
            raise ConfigError(f"norfair distance_threshold must be > 0; got {distance_threshold}.")
        self._norfair = norfair
        self._tracker = norfair.Tracker(
            distance_function="mean_euclidean",
            distance_threshold=float(distance_threshold),
            hit_counter_max=int(hit_counter_max),
            initialization_delay=int(initialization_delay),
        )
        super().__init__(compensate, motion_max_side)
        self.tail_length = int(tail_length)
        self.tracks: list[Track] = []
        self._to_ref = np.eye(3)
        self._history: dict[int, list[tuple[float, float]]] = {}

    def _advance(
        self, det: np.ndarray, frame_gray: np.ndarray | None, px_per_m: float | None
    ) -> list[Track]:
        """One frame in norfair (``px_per_m`` unused); see :meth:`FollowsCamera.update`."""
        self._to_ref = self._to_ref @ np.linalg.inv(as_homogeneous(self.last_motion))
        to_ref, from_ref = self._to_ref[:2], np.linalg.inv(self._to_ref)[:2]
        ref = apply_affine(to_ref, det[:, :2]) if len(det) else np.zeros((0, 2))
        wrapped = [
            self._norfair.Detection(points=ref[i : i + 1], scores=det[i : i + 1, 2], data=i)
            for i in range(len(det))
        ]
        objects = self._tracker.update(detections=wrapped)
        self.tracks = []
        live = set()
        for obj in objects:
            if obj.id is None:
                continue
            x, y = apply_affine(from_ref, obj.estimate.reshape(1, 2))[0]
            last = obj.last_detection
            seen = last is not None and any(last is w for w in wrapped)
            index = int(last.data) if seen else -1
            hist = self._history.setdefault(int(obj.id), [])
            hist.append((float(x), float(y)))
            del hist[: -self.tail_length]
            live.add(int(obj.id))
            conf = float(det[index, 2]) if seen else float(np.mean(last.scores))
            if seen:
                x, y = float(det[index, 0]), float(det[index, 1])
            self.tracks.append(
                Track(
                    id=int(obj.id),
                    x=float(x),
                    y=float(y),
                    confidence=conf,
                    missed=0 if seen else 1,
                    confirmed=True,
                    detection_index=index,
                    history=list(hist),
                )
            )
        for key in [k for k in self._history if k not in live]:
            del self._history[key]
        return list(self.tracks)
