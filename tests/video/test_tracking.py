"""Tracking on synthetic scenes with known tracks: identities, counts, dropouts, false
positives, and camera-motion compensation."""

from __future__ import annotations

from collections import defaultdict

import cv2
import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.camera_motion import (
    CameraMotionEstimator,
    apply_affine,
    ecc,
    optical_flow,
    phase_correlation,
)
from dotloc.tracking.tracker import Tracker
from dotloc.video.line_counter import LineCounter

from .scenes import linear_positions, make_scene, texture, truth_counts

SIZE = (320, 240)
LINE = 120.0


def _static_people(n_frames: int = 40) -> np.ndarray:
    """10 people: 4 walk down across the line, 3 walk up across it, 3 stand still.

    People 0 and 1 pass each other 12 px apart.
    """
    starts = [
        (50, 60),
        (62, 180),
        (100, 40),
        (140, 70),
        (180, 60),
        (220, 190),
        (260, 200),
        (30, 100),
        (290, 150),
        (200, 128),
    ]
    vels = [
        (0, 3),
        (0, -3),
        (0.5, 3.5),
        (-0.5, 2.5),
        (0, 3),
        (0.3, -3),
        (0, -3.5),
        (0, 0),
        (0, 0),
        (0, 0),
    ]
    return linear_positions(np.array(starts), np.array(vels), n_frames)


def _run(scene, tracker: Tracker, with_frames: bool = True):
    counter = LineCounter(y=LINE)
    ids_of_person: dict[int, set[int]] = defaultdict(set)
    person_of_id: dict[int, set[int]] = defaultdict(set)
    for i, (frame, det) in enumerate(scene.pairs(with_frames)):
        confirmed = tracker.update(det, frame)
        counter.update(tracker.tracks, i)
        for t in confirmed:
            if t.missed == 0:
                person = int(scene.truth_ids[i][t.detection_index])
                ids_of_person[person].add(t.id)
                person_of_id[t.id].add(person)
    return counter, ids_of_person, person_of_id


def test_static_camera_counts_and_identities_match_truth() -> None:
    xy = _static_people()
    scene = make_scene(xy, SIZE, noise_px=0.3)
    truth = truth_counts(xy, SIZE, LINE)
    assert truth == {"down": 4, "up": 3}
    counter, ids_of_person, person_of_id = _run(
        scene, Tracker(max_distance=6, compensate=None), False
    )
    assert counter.counts == truth
    assert all(len(ids) == 1 for ids in ids_of_person.values())
    assert all(len(p) == 1 for p in person_of_id.values())
    assert len(ids_of_person) == xy.shape[1]


def test_dropouts_do_not_break_tracks_or_counts() -> None:
    xy = _static_people()
    # Person 0 crosses y=120 at frame 20 and person 1 at frame 20: drop both there, and
    # person 4 for two frames in a row around its crossing.
    drop = {(20, 0), (20, 1), (19, 4), (20, 4), (5, 7)}
    scene = make_scene(xy, SIZE, noise_px=0.3, drop=drop)
    counter, ids_of_person, _ = _run(
        scene, Tracker(max_distance=6, max_missed=2, compensate=None), False
    )
    assert counter.counts == truth_counts(xy, SIZE, LINE)
    assert all(len(ids) == 1 for ids in ids_of_person.values())


def test_false_positives_are_not_confirmed_or_counted() -> None:
    xy = _static_people()
    scene = make_scene(xy, SIZE, noise_px=0.3, false_positives=4, seed=3)
    tracker = Tracker(max_distance=6, min_hits=3, compensate=None)
    counter, ids_of_person, person_of_id = _run(scene, tracker, False)
    assert counter.counts == truth_counts(xy, SIZE, LINE)
    assert -1 not in ids_of_person, "a track was confirmed on false positives only"
    assert all(len(p) == 1 for p in person_of_id.values())


def _moving_camera_scene(n_frames: int = 30):
    """The camera moves 6 px right and 2 px down per frame; people walk down, up or stand."""
    size = (400, 240)
    cam = np.array([6, 2])
    ground_v = [(0, 3), (0, -3), (0, 0)]
    starts, vels = [], []
    for k in range(12):
        vx, vy = ground_v[k % 3]
        starts.append((200 + 16 * k, {3: 105, -3: 200, 0: 150}[vy] + 4 * (k % 2)))
        vels.append((vx - cam[0], vy - cam[1]))
    xy = linear_positions(np.array(starts), np.array(vels), n_frames)
    offsets = np.arange(n_frames)[:, None] * cam[None]
    return make_scene(xy, size, offsets, noise_px=0.2), xy, size


@pytest.mark.parametrize("method", ["phase_correlation", "optical_flow", "ecc"])
def test_moving_camera_is_compensated(method: str) -> None:
    scene, xy, size = _moving_camera_scene()
    truth = truth_counts(xy, size, LINE)
    assert truth["down"] > 0 and truth["up"] > 0
    # Per frame the people move >= 6 px in the image but <= 3 px on the ground: a 4.5 px gate
    # can only follow them once the camera's motion is taken out.
    counter, ids_of_person, person_of_id = _run(scene, Tracker(max_distance=4.5, compensate=method))
    assert counter.counts == truth
    assert len(ids_of_person) == xy.shape[1]
    assert all(len(ids) == 1 for ids in ids_of_person.values())
    assert all(len(p) == 1 for p in person_of_id.values())

    uncompensated, ids_u, _ = _run(scene, Tracker(max_distance=4.5, compensate=None))
    assert uncompensated.counts != truth
    # ...and without compensation identities fragment or are lost.
    assert len(ids_u) < xy.shape[1] or any(len(v) > 1 for v in ids_u.values())


def test_track_positions_and_tails_are_in_current_frame_pixels() -> None:
    scene, xy, _ = _moving_camera_scene(10)
    tracker = Tracker(max_distance=4.5, compensate="phase_correlation")
    for frame, det in scene.pairs():
        tracker.update(det, frame)
    t = next(t for t in tracker.tracks if t.confirmed)
    person = int(scene.truth_ids[-1][t.detection_index])
    assert np.allclose((t.x, t.y), xy[-1, person], atol=1.0)
    # The tail's previous point is the previous detection moved by the camera's motion,
    # i.e. near where the same ground point is in the current frame.
    ground_step = xy[-1, person] - xy[-2, person] - np.array([-6, -2])
    assert np.allclose(np.subtract(t.history[-1], t.history[-2]), ground_step, atol=1.0)
    assert np.allclose((t.vx, t.vy), ground_step, atol=1.0)


def test_phase_correlation_recovers_a_translation() -> None:
    img = texture(320, 240, seed=1)
    moved = cv2.warpAffine(
        img, np.float32([[1, 0, 7.5], [0, 1, -4.25]]), (320, 240), borderMode=cv2.BORDER_REFLECT
    )
    motion = phase_correlation(img, moved)
    assert motion.ok
    assert np.allclose(motion.matrix[:, 2], [7.5, -4.25], atol=0.25)
    # Downscaled estimation is rescaled to full-resolution pixels.
    assert np.allclose(
        phase_correlation(img, moved, max_side=160).matrix[:, 2], [7.5, -4.25], atol=0.5
    )


def test_optical_flow_recovers_a_rotation_and_translation() -> None:
    img = texture(400, 300, seed=2)
    truth = cv2.getRotationMatrix2D((200, 150), 3.0, 1.02)
    truth[:, 2] += (5.0, -3.0)
    moved = cv2.warpAffine(img, truth, (400, 300), borderMode=cv2.BORDER_REFLECT)
    motion = optical_flow(img, moved)
    assert motion.ok
    assert np.allclose(motion.matrix[:, :2], truth[:, :2], atol=0.01)
    assert np.allclose(motion.matrix[:, 2], truth[:, 2], atol=1.0)


def test_ecc_recovers_the_rotation_that_phase_correlation_misses() -> None:
    # a drone yawing 3 degrees between frames: at the frame's corners a translation is off by
    # several pixels, phase correlation refined by ECC is not
    img = cv2.GaussianBlur(texture(400, 300, seed=4), (0, 0), 1.5)
    truth = cv2.getRotationMatrix2D((200, 150), 3.0, 1.0)
    truth[:, 2] += (6.0, -4.0)
    moved = cv2.warpAffine(img, truth, (400, 300), borderMode=cv2.BORDER_REFLECT)
    corners = np.array([[20.0, 20.0], [380.0, 20.0], [20.0, 280.0], [380.0, 280.0]])
    target = apply_affine(truth, corners)

    def worst(matrix):
        return float(np.abs(apply_affine(matrix, corners) - target).max())

    assert worst(phase_correlation(img, moved).matrix) > 5.0
    motion = ecc(img, moved)
    assert motion.ok and worst(motion.matrix) < 1.0
    # started from the previous frame's motion as well, it finds the same
    assert worst(ecc(img, moved, prior=truth).matrix) < 1.0
    est = CameraMotionEstimator("ecc")
    est(img)
    assert worst(est(moved).matrix) < 1.0
    flat = np.full((64, 64), 128, np.uint8)
    assert not ecc(flat, flat).ok  # nothing to align: identity, reported


def test_flat_frames_report_failure_and_identity() -> None:
    est = CameraMotionEstimator("phase_correlation")
    flat = np.full((64, 64), 128, np.uint8)
    est(flat)
    motion = est(flat)
    assert not motion.ok and np.allclose(motion.matrix, np.eye(2, 3))
    assert est.failures == 1
    tracker = Tracker(compensate="optical_flow")
    tracker.update(np.zeros((0, 3)), flat)
    tracker.update(np.zeros((0, 3)), flat)
    assert tracker.motion_failures == 1


def test_bad_arguments_raise_config_errors() -> None:
    with pytest.raises(ConfigError, match="max_distance"):
        Tracker(max_distance=0)
    with pytest.raises(ConfigError, match="motion"):
        Tracker(motion="kalman")
    with pytest.raises(ConfigError, match="camera-motion method"):
        Tracker(compensate="sift")
    with pytest.raises(ConfigError, match=r"\(N, 3\)"):
        Tracker().update(np.zeros((4,)))
    with pytest.raises(ConfigError, match="NaN"):
        Tracker().update(np.array([[np.nan, 1.0, 1.0]]))


def test_rotating_camera_turns_positions_and_velocities() -> None:
    """A yawing drone rotates the image: a track's state must rotate with it."""
    from dotloc.tracking.camera_motion import Motion

    rotation = cv2.getRotationMatrix2D((100.0, 100.0), -90.0, 1.0)  # image turns 90 deg clockwise
    motions = iter([np.eye(2, 3), np.eye(2, 3), rotation])
    tracker = Tracker(max_distance=3.5, compensate="phase_correlation")
    tracker.estimator = lambda frame: Motion(next(motions), True)
    frame = np.zeros((8, 8), np.uint8)
    tracker.update(np.array([[110.0, 100.0, 1.0]]), frame)
    tracker.update(np.array([[113.0, 100.0, 1.0]]), frame)  # moving +x at 3 px / frame
    # After the turn the point (113, 100) is at (100, 113) and its motion is along +y.
    # Without turning the velocity the prediction would be (100, 113) + (3, 0), 4.2 px away.
    (track,) = tracker.update(np.array([[100.0, 116.0, 1.0]]), frame)
    assert track.id == 1 and track.hits == 3
    assert (track.vx, track.vy) == (pytest.approx(0.0, abs=1e-9), pytest.approx(3.0))
    assert np.allclose(track.history[-2], (100.0, 113.0))
