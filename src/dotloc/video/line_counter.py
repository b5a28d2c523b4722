"""Counting people at a horizontal threshold line fixed in the image.

The line is a pixel row of the frame (by default its centre, ``height / 2``), as in the paper's
application: as the drone or the people move, people pass the line in the image. A point is
*below* the line when ``y >= line_y``; ``"down"`` is a crossing from above to below (image y
increasing) and ``"up"`` the reverse. Positions are compared in each frame's own pixels, so a
crossing can come from the people's motion, the drone's, or both.

* :class:`PaperLineCounter` is the paper's counter, which has no tracking: detections of
  consecutive frames are paired one-to-one by nearest neighbour within ``radius`` pixels and a
  pair on opposite sides of the line counts as one crossing. Its limits, which the paper notes:
  people must actually pass the line in the image, so the drone has to fly against the crowd
  (or with it, faster); a pairing mistake, a missed detection in the crossing frame or a point
  jittering on the line miscounts, and nobody is ever recognised twice (a person who crosses
  back and forth is counted every time).
* :class:`LineCounter` counts confirmed *tracks* (:mod:`dotloc.tracking.tracker`): each track id
  at most once per direction. Crossings made while a track is still tentative are remembered
  and counted when it is confirmed, so false positives that never confirm are never counted.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from numbers import Real

import numpy as np
from scipy.spatial import cKDTree

from dotloc.errors import ConfigError
from dotloc.video.detections import TrackView, as_detections

DIRECTIONS = ("down", "up")


@dataclass(frozen=True)
class Crossing:
    """One counted crossing: where (current-frame pixels) and when it was seen past the line."""

    frame: int
    direction: str
    x: float
    y: float
    confidence: float
    track_id: int = -1


def check_line_y(line_y: object) -> float | None:
    """``line_y`` as a float (or None); refuses what is not a finite number of pixels."""
    if line_y is None:
        return None
    if isinstance(line_y, bool) or not isinstance(line_y, Real) or not math.isfinite(line_y):
        raise ConfigError(
            f"line_y (video.line_y) must be a pixel row (a finite number) or null for the frame "
            f"centre; got {line_y!r}."
        )
    return float(line_y)


def check_line_in_frame(line_y: float, frame_height: int) -> None:
    """Refuse a line no one can cross: on or outside the frame's first / last row."""
    if not 0 < line_y < frame_height:
        raise ConfigError(
            f"line_y={line_y:g} (video.line_y) lies outside the frame: its rows are 0 to "
            f"{frame_height - 1}, so no one could cross the line and every count would be 0. "
            f"Give a row between 1 and {frame_height - 1}, or null for the frame centre "
            f"({frame_height / 2:g})."
        )


def resolve_line_y(line_y: float | None, frame_height: int | None) -> float:
    """The line's row: ``line_y`` if given, else the frame centre ``frame_height / 2``.

    With ``frame_height`` known, a ``line_y`` outside the frame is refused.
    """
    line_y = check_line_y(line_y)
    if line_y is not None:
        if frame_height is not None:
            check_line_in_frame(line_y, frame_height)
        return line_y
    if frame_height is None:
        raise ConfigError(
            "The threshold line defaults to the frame centre: give frame_height or line_y."
        )
    return frame_height / 2.0


class _Line:
    """The line's row, resolved (and checked against the frame) on the first frame."""

    line_y: float | None
    _height_checked: bool

    def _resolve(self, frame_height: int | None) -> None:
        if self.line_y is None:
            self.line_y = resolve_line_y(None, frame_height)
        elif frame_height is not None and not self._height_checked:
            check_line_in_frame(self.line_y, frame_height)
        self._height_checked = self._height_checked or frame_height is not None


class LineCounter(_Line):
    """Count unique tracks crossing a horizontal image line, each direction separately."""

    def __init__(self, y: float | None = None, frame_height: int | None = None) -> None:
        y = check_line_y(y)
        self.line_y = (
            None if y is None and frame_height is None else resolve_line_y(y, frame_height)
        )
        self._height_checked = frame_height is not None
        self.counted: dict[str, set[int]] = {d: set() for d in DIRECTIONS}
        self.crossings: list[Crossing] = []
        self._side: dict[int, bool] = {}
        self._pending: dict[int, list[Crossing]] = {}

    @property
    def counts(self) -> dict[str, int]:
        """Number of unique tracks counted in each direction."""
        return {d: len(ids) for d, ids in self.counted.items()}

    def update(
        self, tracks: Iterable[TrackView], frame_index: int, frame_height: int | None = None
    ) -> list[Crossing]:
        """Feed this frame's live tracks (tentative ones too); returns the newly counted crossings.

        Only tracks detected in this frame (``missed == 0``) are looked at, so a crossing is
        placed at a real detection; the line defaults to ``frame_height / 2`` on first use.
        """
        self._resolve(frame_height)
        new: list[Crossing] = []
        for t in tracks:
            if t.missed:
                continue
            below = t.y >= self.line_y
            before = self._side.get(t.id)
            self._side[t.id] = below
            if before is not None and before != below:
                crossing = Crossing(
                    frame_index, "down" if below else "up", t.x, t.y, t.confidence, t.id
                )
                self._pending.setdefault(t.id, []).append(crossing)
            if t.confirmed and t.id in self._pending:
                for c in self._pending.pop(t.id):
                    if c.track_id not in self.counted[c.direction]:
                        self.counted[c.direction].add(c.track_id)
                        new.append(c)
        self.crossings.extend(new)
        return new

    def forget(self, live_ids: Iterable[int]) -> None:
        """Drop the state of tracks no longer alive (keeps memory bounded on long videos)."""
        live = set(live_ids)
        for store in (self._side, self._pending):
            for key in [k for k in store if k not in live]:
                del store[key]


class PaperLineCounter(_Line):
    """The paper's tracking-free counter: nearest-neighbour pairs across the line (see module)."""

    def __init__(
        self, y: float | None = None, radius: float = 20.0, frame_height: int | None = None
    ) -> None:
        if radius <= 0:
            raise ConfigError(f"PaperLineCounter radius must be positive; got {radius}.")
        y = check_line_y(y)
        self.line_y = (
            None if y is None and frame_height is None else resolve_line_y(y, frame_height)
        )
        self._height_checked = frame_height is not None
        self.radius = float(radius)
        self.count: dict[str, int] = {d: 0 for d in DIRECTIONS}
        self.crossings: list[Crossing] = []
        self._prev = np.zeros((0, 3))

    @property
    def counts(self) -> dict[str, int]:
        """Number of crossings counted in each direction."""
        return dict(self.count)

    def update(
        self, detections: np.ndarray, frame_index: int, frame_height: int | None = None
    ) -> list[Crossing]:
        """Feed this frame's detections (N, 3); returns the crossings counted in this frame."""
        self._resolve(frame_height)
        det = as_detections(detections)
        new: list[Crossing] = []
        for i, j in _nearest_pairs(self._prev[:, :2], det[:, :2], self.radius):
            before, after = self._prev[i, 1] >= self.line_y, det[j, 1] >= self.line_y
            if before != after:
                direction = "down" if after else "up"
                self.count[direction] += 1
                new.append(
                    Crossing(
                        frame_index, direction, float(det[j, 0]), float(det[j, 1]), float(det[j, 2])
                    )
                )
        self._prev = det[:, :3].copy()
        self.crossings.extend(new)
        return new


def _nearest_pairs(a: np.ndarray, b: np.ndarray, radius: float) -> list[tuple[int, int]]:
    """One-to-one pairs (i, j), closest first, of points of ``a`` and ``b`` within ``radius``."""
    if len(a) == 0 or len(b) == 0:
        return []
    sparse = cKDTree(a).sparse_distance_matrix(cKDTree(b), radius, output_type="ndarray")
    order = np.argsort(sparse["v"], kind="stable")
    used_a, used_b, pairs = set(), set(), []
    for k in order:
        i, j = int(sparse["i"][k]), int(sparse["j"][k])
        if i not in used_a and j not in used_b:
            used_a.add(i)
            used_b.add(j)
            pairs.append((i, j))
    return pairs
