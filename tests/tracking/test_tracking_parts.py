"""Tracker parts: metric gate, widening gate, confidence births, sparse assignment, stitching,
simulated detections and the norfair adapter."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from dotloc.errors import ConfigError
from dotloc.tracking.assignment import assign_pairs
from dotloc.tracking.mot import TrackSet
from dotloc.tracking.simulate import DetectionNoise, simulate_detections
from dotloc.tracking.stitching import StitchOptions, flight_transforms, stitch_tracks, to_flight
from dotloc.tracking.tracker import Tracker
from dotloc.tracking.trackers import build_tracker


def _walk(tracker, positions, px_per_m=None):
    ids = []
    for p in positions:
        tracker.update(np.array([[p[0], p[1], 0.9]]), None, px_per_m)
        ids.append([t.id for t in tracker.tracks if t.missed == 0])
    return ids


def test_metric_gate_follows_the_scale():
    # a person stepping 30 px per frame: lost with a 20 px gate, kept with 1 m at 40 px/m
    path = [(10 + 30 * k, 50) for k in range(5)]
    pixel = _walk(Tracker(max_distance=20, compensate=None, motion="static"), path)
    assert len({i for f in pixel for i in f}) == 5
    metric = Tracker(max_distance=20, gate_m=1.0, compensate=None, motion="static")
    assert len({i for f in _walk(metric, path, px_per_m=40.0) for i in f}) == 1
    assert metric.gate == 40.0
    with pytest.raises(ConfigError, match="px_per_m must be a positive"):
        metric.update(None, None, px_per_m=-1)


def test_gate_widens_while_missed():
    # seen at x=0, missed two frames, found again 50 px away (static model, gate 20 px)
    frames = [[(0, 0)], [], [], [(50, 0)]]

    def run(growth):
        tr = Tracker(
            max_distance=20, max_missed=3, compensate=None, motion="static", gate_growth=growth
        )
        for f in frames:
            tr.update(np.array([[x, y, 1.0] for x, y in f]).reshape(-1, 3))
        return {t.id for t in tr.tracks if t.missed == 0}

    # two misses at matching time: the gate is 20 * (1 + growth * 2) px
    assert run(0.0) == {2}  # 20 px: a new id
    assert run(0.5) == {2}  # 40 px < 50 px: still a new id
    assert run(1.0) == {1}  # 60 px: found again


def test_birth_confidence():
    tr = Tracker(compensate=None, birth_confidence=0.5, min_hits=1)
    tr.update(np.array([[10, 10, 0.3], [100, 100, 0.8]]))
    assert [(t.x, t.y) for t in tr.tracks] == [(100.0, 100.0)]
    tr.update(np.array([[101, 100, 0.2]]))  # a weak detection still continues a track
    assert tr.tracks[0].missed == 0 and tr.tracks[0].x == 101.0
    with pytest.raises(ConfigError, match="gate_growth"):
        Tracker(gate_growth=-1)


def test_sparse_assignment_equals_dense_hungarian():
    rng = np.random.default_rng(0)
    for _ in range(20):
        a, b = rng.random((30, 2)) * 100, rng.random((25, 2)) * 100
        d = np.hypot(*(a[:, None] - b[None]).transpose(2, 0, 1))
        r, c = np.nonzero(d <= 15)
        rows, cols = assign_pairs(r, c, d[r, c], 30, 25)
        dense = np.where(d <= 15, d, 1e9)
        dr, dc = linear_sum_assignment(dense)
        keep = dense[dr, dc] < 1e9
        assert len(rows) == keep.sum()
        assert d[rows, cols].sum() == pytest.approx(d[dr[keep], dc[keep]].sum())
        assert len(set(rows)) == len(rows) and len(set(cols)) == len(cols)


def test_stitching_links_a_gap_and_drops_weak_tracks():
    # id 1 walks right 5 px/frame over frames 1-5, id 2 continues at frames 8-10; id 3 far
    rows = [[t, 1, 5 * t, 50, 0.9] for t in range(1, 6)]
    rows += [[t, 2, 5 * t, 50, 0.9] for t in range(8, 11)]
    rows += [[t, 3, 300, 200, 0.9] for t in range(8, 11)]
    rows += [[4, 4, 150, 150, 0.2]]  # a one-row false track
    rows = np.array(rows, float)
    out = stitch_tracks(rows, options=StitchOptions(max_gap=3, radius_px=5, speed_px=1))
    assert sorted(np.unique(out[:, 1])) == [1, 3, 4]
    assert (out[out[:, 0] >= 8][:, 1] != 2).all()
    out = stitch_tracks(rows, options=StitchOptions(max_gap=2, radius_px=5, speed_px=1))
    assert 2 in out[:, 1]  # gap of 3 frames > max_gap
    out = stitch_tracks(rows, options=StitchOptions(max_gap=3, min_length=2, min_confidence=0.5))
    assert 4 not in out[:, 1]


def test_long_gap_reidentification_links_only_unambiguous_returns():
    # 10 px per metre. Person 1 walks 5 px (0.5 m/s) per frame over frames 1-6 and is seen
    # again on the same line over frames 30-35 (id 2); person 3 stands at (400, 300) over
    # frames 1-6 and again (id 4) over frames 31-36, 3 px away
    walk = [[t, 1, 5 * t, 50, 0.9] for t in range(1, 7)]
    walk += [[t, 2, 5 * t + 2, 50, 0.9] for t in range(30, 36)]
    stand = [[t, 3, 400, 300, 0.9] for t in range(1, 7)]
    stand += [[t, 4, 403, 300, 0.9] for t in range(31, 37)]
    rows = np.array(walk + stand, float)
    opts = StitchOptions(max_gap=3, long_gap=40, long_radius_m=1.0, long_drift_mps=0.05)
    out = stitch_tracks(rows, None, 10.0, opts)
    assert set(out[:, 1]) == {1, 3}
    # a second person standing 4 px from the first one's return: no clear best, no link
    other = [[t, 5, 400, 304, 0.9] for t in range(31, 37)]
    out = stitch_tracks(np.vstack([rows, other]), None, 10.0, opts)
    assert {3, 4, 5} <= set(out[:, 1]) and 2 not in out[:, 1]
    # off without the altitude, with long_gap 0, and beyond long_gap
    assert set(stitch_tracks(rows, None, None, opts)[:, 1]) == {1, 2, 3, 4}
    assert set(stitch_tracks(rows, None, 10.0, StitchOptions(max_gap=3))[:, 1]) == {1, 2, 3, 4}
    short = StitchOptions(max_gap=3, long_gap=20, long_radius_m=1.0, long_drift_mps=0.05)
    assert set(stitch_tracks(rows, None, 10.0, short)[:, 1]) == {1, 2, 3, 4}
    # one-row tracks have no line to extrapolate
    blip = np.array([[1, 7, 600, 100, 0.9], [30, 8, 600, 100, 0.9]], float)
    assert set(stitch_tracks(blip, None, 10.0, opts)[:, 1]) == {7, 8}
    # a person standing, one point jittered 3 px: the fitted line drifts 0.43 px per frame,
    # 11 px by their return 25 frames later; placed where they stand, they are 0.5 px away
    xs = [400, 400, 400, 400, 400, 403]
    still = [[t, 9, x, 100, 0.9] for t, x in zip(range(1, 7), xs, strict=True)]
    still += [[t, 10, 401, 100, 0.9] for t in range(31, 36)]
    tight = {"max_gap": 3, "long_gap": 40, "long_radius_m": 0.3, "long_drift_mps": 0.01}
    assert set(stitch_tracks(np.array(still, float), None, 10.0, StitchOptions(**tight))[:, 1]) == {9}
    no_stand = StitchOptions(**tight, long_stand_mps=0.0)
    assert set(stitch_tracks(np.array(still, float), None, 10.0, no_stand)[:, 1]) == {9, 10}
    with pytest.raises(ConfigError, match="long_min_rows"):
        StitchOptions(long_min_rows=1)
    with pytest.raises(ConfigError, match="long_drift_mps"):
        StitchOptions(long_drift_mps=-0.1)
    with pytest.raises(ConfigError, match="long_ratio"):
        StitchOptions(long_ratio=0.0)


def test_flight_transforms_follow_the_camera():
    # the camera moves so that ground points shift +10 px in x each frame
    step = np.array([[1.0, 0, 10], [0, 1.0, 0]])
    tf = flight_transforms([np.eye(3)[:2], step, step])
    rows = np.array([[1, 1, 100, 5, 1], [2, 1, 110, 5, 1], [3, 1, 120, 5, 1]], float)
    np.testing.assert_allclose(to_flight(rows, tf), [[100, 5]] * 3)
    # a standing person under a moving camera: stitched across a gap in flight coordinates
    gap_rows = np.array([[1, 1, 100, 5, 1], [3, 2, 120, 5, 1]], float)
    out = stitch_tracks(gap_rows, tf, options=StitchOptions(max_gap=2, radius_px=3, speed_px=0))
    assert set(out[:, 1]) == {1}


def test_simulated_detections():
    gt = TrackSet("s", 3, [[t, i, 10 * i, 20, 1] for t in (1, 2, 3) for i in range(1, 51)])
    noise = DetectionNoise(miss=0.2, false_positives=3, jitter=1.0, seed=4)
    dets = simulate_detections(gt, (640, 480), noise)
    assert len(dets) == 3
    again = simulate_detections(gt, (640, 480), noise)
    assert all(np.array_equal(a, b) for a, b in zip(dets, again, strict=True))
    n = sum(len(d) for d in dets)
    assert 100 < n < 150 + 20  # about 0.8 * 150 true + 9 false
    assert all(((d[:, 2] > 0) & (d[:, 2] < 1)).all() for d in dets)
    with pytest.raises(ConfigError, match="miss"):
        DetectionNoise(miss=1.0)


def test_build_tracker_choices():
    assert isinstance(build_tracker({"name": "dotloc", "max_distance": 7, "stitch": {}}), Tracker)
    with pytest.raises(ConfigError, match="tracker.name='kalman'"):
        build_tracker({"name": "kalman"})
    with pytest.raises(ConfigError, match="tracker \\(dotloc\\)"):
        build_tracker({"name": "dotloc", "gate": 3})


def test_norfair_adapter_keeps_one_id():
    pytest.importorskip("norfair")
    tr = build_tracker(
        {"name": "norfair", "distance_threshold": 15, "compensate": None, "initialization_delay": 0}
    )
    ids = set()
    for k in range(8):
        tr.update(np.array([[20.0 + 3 * k, 40.0, 0.9], [200.0, 100.0 - 2 * k, 0.8]]))
        ids |= {t.id for t in tr.tracks if t.missed == 0}
    assert len(ids) == 2
    seen = [t for t in tr.tracks if t.missed == 0]
    assert sorted(t.detection_index for t in seen) == [0, 1]
