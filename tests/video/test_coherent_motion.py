"""Coherent first steps for tracks seen once: hand-built cases and a walking group."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.coherent_motion import coherent_steps
from dotloc.tracking.tracker import Tracker


def test_a_group_shares_its_step_and_a_standing_person_takes_none():
    # three tracks seen once, 10 px apart; everyone walked 30 px right, and one stray point
    # lies 8 px from the first track: the shared step explains all three, the stray one
    fresh = np.array([[100.0, 100.0], [110.0, 100.0], [120.0, 100.0]])
    det = np.vstack([fresh + [30.0, 0.0], [[104.0, 107.0]]])
    steps = coherent_steps(fresh, det, np.zeros((0, 2)), np.zeros((0, 2)), search=60, support=4)
    np.testing.assert_allclose(steps, [[30.0, 0.0]] * 3)
    # a person standing (own point 1 px away) beside a free point 12 px away: no step
    steps = coherent_steps(
        [[50.0, 50.0]], [[51.0, 50.0], [62.0, 50.0]], np.zeros((0, 2)), np.zeros((0, 2)), 60, 4
    )
    np.testing.assert_allclose(steps, [[0.0, 0.0]])
    # a lone walker: its only point in reach is the step
    steps = coherent_steps([[0.0, 0.0]], [[25.0, 20.0]], np.zeros((0, 2)), np.zeros((0, 2)), 60, 4)
    np.testing.assert_allclose(steps, [[25.0, 20.0]])
    # nothing within the search radius: no step
    steps = coherent_steps([[0.0, 0.0]], [[80.0, 0.0]], np.zeros((0, 2)), np.zeros((0, 2)), 60, 4)
    np.testing.assert_allclose(steps, [[0.0, 0.0]])


def test_points_of_confirmed_tracks_are_not_candidates_and_their_velocity_votes():
    fresh = np.array([[0.0, 0.0]])
    det = np.array([[20.0, 0.0], [0.0, 30.0]])
    # a confirmed track predicted at (20, 0) owns that point: the other is the step
    steps = coherent_steps(fresh, det, [[20.0, 0.5]], [[5.0, 5.0]], search=60, support=4)
    np.testing.assert_allclose(steps, [[0.0, 30.0]])
    # two free points, equally explained by the track alone; a confirmed neighbour (out of
    # the way at (40, 40)) walking (0, 30) per frame tips the choice to that step
    det = np.array([[20.0, 0.0], [0.0, 30.0]])
    steps = coherent_steps(fresh, det, [[40.0, 40.0]], [[0.0, 30.0]], search=60, support=4)
    np.testing.assert_allclose(steps, [[0.0, 30.0]])
    assert coherent_steps(np.zeros((0, 2)), det, np.zeros((0, 2)), np.zeros((0, 2)), 60, 4).shape == (0, 2)


def _group(n_frames: int = 6, step: float = 10.0, spacing: float = 10.0) -> list[np.ndarray]:
    # three people in a line walking along it, one spacing per frame: the person behind
    # steps into the spot the one ahead left
    xs = np.array([0.0, spacing, 2 * spacing]) + 100.0
    return [np.column_stack([xs + step * t, np.full(3, 50.0), np.full(3, 0.9)]) for t in range(n_frames)]


def _ids_per_person(tracker: Tracker, frames: list[np.ndarray]) -> list[set[int]]:
    people: list[set[int]] = [set(), set(), set()]
    for det in frames:
        tracker.update(det)
        for t in tracker.tracks:
            if t.missed == 0 and t.confirmed:
                people[t.detection_index].add(t.id)
    return people


def test_coherent_steps_keep_a_walking_group_apart():
    frames = _group()
    zero = _ids_per_person(Tracker(max_distance=15, compensate=None), frames)
    coherent = _ids_per_person(
        Tracker(max_distance=15, compensate=None, fresh_motion="coherent"), frames
    )
    # predicted where it was, each new track takes the person behind: the ids shift
    assert any(len(ids) != 1 for ids in zero)
    assert all(len(ids) == 1 for ids in coherent)
    assert len(set().union(*coherent)) == 3


def test_a_guessed_first_step_needs_a_third_detection_unless_confident():
    def confirmed_after(frames, **kw):
        tr = Tracker(max_distance=15, compensate=None, fresh_motion="coherent", **kw)
        out = []
        for det in frames:
            tr.update(np.array(det))
            out.append(any(t.confirmed for t in tr.tracks))
        return out

    weak = [[[0.0, 0.0, 0.2]], [[30.0, 0.0, 0.2]], [[60.0, 0.0, 0.2]]]
    assert confirmed_after(weak, guess_confidence=0.5) == [False, False, True]
    strong = [[[0.0, 0.0, 0.9]], [[30.0, 0.0, 0.9]]]
    assert confirmed_after(strong, guess_confidence=0.5) == [False, True]
    standing = [[[0.0, 0.0, 0.2]], [[1.0, 0.0, 0.2]]]  # no guess: min_hits as usual
    assert confirmed_after(standing, guess_confidence=0.5) == [False, True]
    with pytest.raises(ConfigError, match="fresh_motion"):
        Tracker(fresh_motion="kalman")
    with pytest.raises(ConfigError, match="guess_confidence"):
        Tracker(guess_confidence=1.5)


def test_step_m_bounds_the_first_step_in_metres():
    def second_id(step_m):
        tr = Tracker(max_distance=15, compensate=None, fresh_motion="coherent", step_m=step_m)
        tr.update(np.array([[0.0, 0.0, 0.9]]), None, 10.0)  # 10 px per metre
        tr.update(np.array([[30.0, 0.0, 0.9]]), None, 10.0)  # a 3 m step
        return [t.id for t in tr.tracks if t.missed == 0]

    assert second_id(4.0) == [1]  # within reach: the same person
    assert second_id(2.0) == [2]  # out of reach: a new track
    with pytest.raises(ConfigError, match="step_m"):
        Tracker(step_m=0.0)
