"""The threshold-line counters: the paper's tracking-free rule and the per-track counter."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.tracker import Track
from dotloc.video.line_counter import LineCounter, PaperLineCounter


def _track(tid: int, y: float, confirmed: bool = True, missed: int = 0, x: float = 10.0) -> Track:
    return Track(id=tid, x=x, y=y, confidence=0.9, confirmed=confirmed, missed=missed)


def _feed(counter: LineCounter, per_frame: list[list[Track]]) -> list:
    new = []
    for i, tracks in enumerate(per_frame):
        new += counter.update(tracks, i)
    return new


def test_line_defaults_to_frame_centre() -> None:
    counter = LineCounter()
    counter.update([], 0, frame_height=240)
    assert counter.line_y == 120.0
    assert PaperLineCounter(frame_height=1080).line_y == 540.0
    with pytest.raises(ConfigError, match="frame_height"):
        LineCounter().update([], 0)


def test_each_track_counted_once_per_direction() -> None:
    ys = {1: [100, 110, 119, 120, 130], 2: [150, 130, 121, 119, 100], 3: [118, 122, 118, 122, 118]}
    frames = [[_track(tid, ys[tid][i]) for tid in ys] for i in range(5)]
    counter = LineCounter(y=120)
    new = _feed(counter, frames)
    # Track 1 goes down at frame 3 (y == line counts as below), track 2 up at frame 3,
    # track 3 oscillates: one down and one up, never more.
    assert counter.counts == {"down": 2, "up": 2}
    assert sorted((c.track_id, c.direction, c.frame) for c in new) == [
        (1, "down", 3),
        (2, "up", 3),
        (3, "down", 1),
        (3, "up", 2),
    ]
    assert counter.crossings == new


def test_tentative_crossing_counted_on_confirmation_and_unconfirmed_never() -> None:
    frames = [
        [_track(1, 110, confirmed=False), _track(2, 110, confirmed=False)],
        [_track(1, 125, confirmed=False), _track(2, 125, confirmed=False)],
        [_track(1, 130, confirmed=True)],
    ]
    counter = LineCounter(y=120)
    new = _feed(counter, frames)
    assert counter.counts == {"down": 1, "up": 0}
    # Counted at the position and frame where it was first seen past the line.
    assert [(c.track_id, c.frame, c.y) for c in new] == [(1, 1, 125)]


def test_coasting_tracks_are_not_looked_at() -> None:
    frames = [[_track(1, 110)], [_track(1, 125, missed=1)], [_track(1, 126)]]
    new = _feed(LineCounter(y=120), frames)
    assert [(c.frame, c.y) for c in new] == [(2, 126)]


def test_paper_counter_pairs_nearest_across_the_line() -> None:
    counter = PaperLineCounter(y=100, radius=10)
    counter.update(np.array([[10, 95, 0.9], [50, 105, 0.8], [90, 95, 0.7]]), 0)
    # 10: crosses down; 50: crosses up; 90: jumps 30 px (outside radius): not paired.
    new = counter.update(np.array([[11, 101, 0.9], [50, 98, 0.8], [90, 125, 0.7]]), 1)
    assert counter.counts == {"down": 1, "up": 1}
    assert sorted((c.direction, c.x) for c in new) == [("down", 11.0), ("up", 50.0)]
    assert all(c.track_id == -1 for c in new)


def test_paper_counter_pairs_one_to_one() -> None:
    counter = PaperLineCounter(y=100, radius=10)
    counter.update(np.array([[10, 98, 1.0]]), 0)
    counter.update(np.array([[10, 102, 1.0], [12, 103, 1.0]]), 1)
    assert counter.counts == {"down": 1, "up": 0}


def test_paper_counter_recounts_a_jittering_point() -> None:
    """The documented limit: without identities a point oscillating on the line counts each time."""
    paper, tracks = PaperLineCounter(y=100, radius=10), LineCounter(y=100)
    for i, y in enumerate([98, 102, 98, 102, 98]):
        paper.update(np.array([[10, y, 1.0]]), i)
        tracks.update([_track(7, y)], i)
    assert paper.counts == {"down": 2, "up": 2}
    assert tracks.counts == {"down": 1, "up": 1}
