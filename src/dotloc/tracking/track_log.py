"""What a tracker did over a sequence: its tracks' rows and the camera's motion, frame by frame.

:class:`TrackLog` is filled after every tracker update, by
:class:`~dotloc.tracking.video_counter.VideoCounter` (both ``src/predict.py`` on a video and
``src/track.py`` go through it) or by :func:`~dotloc.tracking.run.track_sequence` without
video outputs. :meth:`TrackLog.rows` are the rows of a tracks file: every row of every track
that was ever confirmed, its tentative first rows included, frames numbered from 1 in the
order they were processed; :meth:`TrackLog.tracks` stitches them when asked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dotloc.tracking.camera_motion import IDENTITY
from dotloc.tracking.stitching import StitchOptions, flight_transforms, stitch_tracks


class TrackLog:
    """Rows (frame, id, x, y, confidence) of the live tracks and the motion, per update."""

    def __init__(self) -> None:
        self._rows: list[np.ndarray] = []
        self._confirmed: set[int] = set()
        self.motions: list[np.ndarray] = []
        self.n_frames = 0

    def record(self, tracker: Any) -> None:
        """After ``tracker.update``: its tracks seen in this frame, and its last motion."""
        self.n_frames += 1
        live = [k for k in tracker.tracks if k.missed == 0]
        self._confirmed.update(k.id for k in live if k.confirmed)
        if live:
            rows = [(self.n_frames, k.id, k.x, k.y, k.confidence) for k in live]
            self._rows.append(np.array(rows, float))
        self.motions.append(np.asarray(tracker.last_motion, float).copy())

    def rows(self) -> np.ndarray:
        """Rows of every track that was ever confirmed (tentative first rows included)."""
        rows = np.concatenate(self._rows) if self._rows else np.zeros((0, 5))
        return rows[np.isin(rows[:, 1], list(self._confirmed))] if len(rows) else rows

    def tracks(
        self, stitch: StitchOptions | None = None, px_per_m: float | None = None
    ) -> np.ndarray:
        """:meth:`rows`, stitched in flight coordinates when ``stitch`` is given."""
        rows = self.rows()
        if stitch is None:
            return rows
        motions = self.motions if self.motions else [IDENTITY.copy()]
        return stitch_tracks(rows, flight_transforms(motions), px_per_m, stitch)
