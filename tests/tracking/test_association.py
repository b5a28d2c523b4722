"""Association without forced pairs, the matching cascade and colour re-identification."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.tracking.appearance import AppearanceOptions, appearance_distance, describe
from dotloc.tracking.assignment import assign_pairs
from dotloc.tracking.tracker import Tracker


def test_min_cost_assignment_does_not_chain():
    # track 0 can reach detection 1 (15 px), which is track 1's (2 px away): one pair either way
    rows = np.array([0, 1])
    cols = np.array([1, 1])
    cost = np.array([15.0, 2.0])
    r, c = assign_pairs(rows, cols, cost, 2, 2, unmatched=np.array([20.0, 20.0]))
    assert r.tolist() == [1] and c.tolist() == [1]
    # a chain: track k (1..4) has its own detection k 2 px away and detection k + 1 14 px away;
    # track 0's person walked off, and the walker's new detection 5 is in reach of track 4 only.
    # Maximising the number of pairs shifts every identity by one (5 pairs, cost 70); leaving
    # track 0 and detection 5 unmatched costs 4 * 2 + 2 * 20 = 48
    n = 5
    rows = np.array([0] + [k for k in range(1, n) for _ in (0, 1)])
    cols = np.array([1] + [c for k in range(1, n) for c in (k, k + 1)])
    cost = np.array([14.0] + [d for k in range(1, n) for d in (2.0, 14.0)])
    r, c = assign_pairs(rows, cols, cost, n, n + 1)
    assert dict(zip(r.tolist(), c.tolist(), strict=True)) == {k: k + 1 for k in range(n)}
    r, c = assign_pairs(rows, cols, cost, n, n + 1, unmatched=np.full(n, 20.0))
    assert dict(zip(r.tolist(), c.tolist(), strict=True)) == {k: k for k in range(1, n)}


def test_min_cost_tracker_keeps_identities_when_a_walker_leaves_its_gate():
    # a standing row of people 12 px apart; a walker passes 12 px beside them at 30 px per
    # frame, out of its own 20 px gate but in reach of the standing people's tracks
    xs = np.arange(0, 120, 12.0)
    frames = []
    for t in range(6):
        row = np.column_stack([xs, np.full_like(xs, 50.0), np.full_like(xs, 0.9)])
        frames.append(np.vstack([row, [[6.0 + 30.0 * t, 62.0, 0.9]]]))

    def standing_ids(assignment):
        tr = Tracker(max_distance=20, compensate=None, motion="static", assignment=assignment)
        for f in frames:
            tr.update(f)
        by_x = {round(t.x): t.id for t in tr.tracks if t.missed == 0 and round(t.y) == 50}
        return [by_x[round(x)] for x in xs]

    # maximising pairs hands identities along the row as the walker passes
    assert standing_ids("max_pairs") != list(range(1, len(xs) + 1))
    assert standing_ids("min_cost") == list(range(1, len(xs) + 1))  # the first frame's ids
    with pytest.raises(ConfigError, match="tracker.assignment"):
        Tracker(assignment="greedy")


def test_cascade_matches_a_lone_walker_but_not_in_a_crowd():
    # a person seen once walks 45 px in a frame: the cascade's far stage (2 m at 30 px/m)
    # picks it up when it is the only candidate, and not when two detections are in reach
    def ids(second):
        tr = Tracker(
            max_distance=20, compensate=None, motion="static", cascade=True, new_gate_m=2.0
        )
        tr.px_per_m = 30.0
        tr.update(np.array([[100.0, 100.0, 0.9]]))
        tr.update(np.array(second))
        return sorted(t.id for t in tr.tracks if t.missed == 0)

    assert ids([[145.0, 100.0, 0.9]]) == [1]
    assert ids([[145.0, 100.0, 0.9], [100.0, 150.0, 0.9]]) == [2, 3]


def _frame(colours: dict[tuple[int, int], tuple[int, int, int]], size=(64, 96)) -> np.ndarray:
    img = np.full((*size, 3), 128, np.uint8)
    for (x, y), bgr in colours.items():
        img[y - 5 : y + 6, x - 5 : x + 6] = bgr
    return img


def test_describe_hand_values():
    red = (0, 0, 255)  # BGR
    img = _frame({(20, 20): red})
    opts = AppearanceOptions(head_px=2.0, body_px=4.0)
    d = describe(img, np.array([[20, 20], [70, 40]]), opts)
    assert d.shape == (2, 6)
    # pure red in OpenCV's 8-bit L*a*b*: L 53.2, a +80, b +67 (within the 8-bit rounding)
    np.testing.assert_allclose(d[0, :3], [53.3, 80, 67], atol=1.5)
    np.testing.assert_allclose(d[0, 3:], d[0, :3], atol=1e-9)  # head and body both red
    np.testing.assert_allclose(d[1], [53.7, 0, 0, 53.7, 0, 0], atol=1.0)  # grey 128
    assert appearance_distance(d[:1], d[:1])[0] == 0.0
    assert appearance_distance(d[:1], d[1:])[0] > 50
    # a point whose window is wholly outside the frame is unknown
    assert np.isnan(describe(img, np.array([[-50.0, -50.0]]), opts)).all()
    with pytest.raises(ConfigError, match="BGR"):
        describe(img[:, :, 0], np.array([[1.0, 1.0]]), opts)
    with pytest.raises(ConfigError, match="appearance.weight"):
        AppearanceOptions(weight=-1)


def test_appearance_keeps_two_crossing_people_apart():
    # two people 8 px apart swap sides in one frame (each 8 px off its static prediction,
    # 0 px off the other's); colour keeps the identities, position alone swaps them
    red, blue = (0, 0, 255), (255, 0, 0)
    f1 = _frame({(40, 30): red, (48, 30): blue})
    f2 = _frame({(48, 30): red, (40, 30): blue})
    det1 = np.array([[40, 30, 0.9], [48, 30, 0.9]], float)
    det2 = np.array([[48, 30, 0.9], [40, 30, 0.9]], float)

    def colour_of_id(appearance):
        tr = Tracker(
            max_distance=20, compensate=None, motion="static", min_hits=1, appearance=appearance
        )
        tr.update(det1, f1)
        first = {t.id: round(t.x) for t in tr.tracks}
        tr.update(det2, f2)
        second = {t.id: round(t.x) for t in tr.tracks}
        return first, second

    first, second = colour_of_id(None)
    assert second == first  # by position: id at x=40 stays at 40 (now blue)
    first, second = colour_of_id({"weight": 0.05, "head_px": 2.0, "body_px": 3.5})
    assert second == {k: (48 if v == 40 else 40) for k, v in first.items()}  # follows colour
    with pytest.raises(ConfigError, match="tracker.appearance"):
        Tracker(appearance={"colour": 1})


def test_births_at_the_edge_from_confidence():
    # one frame each: a confident person at the left edge, one inside, a weak one at the edge
    frame = np.zeros((100, 200), np.uint8)
    det = np.array([[3.0, 50.0, 0.9], [100.0, 50.0, 0.9], [197.0, 50.0, 0.5]])

    def confirmed(**kw):
        tr = Tracker(compensate=None, min_hits=2, **kw)
        tr.update(det, frame)
        return sorted((round(t.x), t.confirmed) for t in tr.tracks)

    assert confirmed() == [(3, False), (100, False), (197, False)]
    assert confirmed(edge_confidence=0.8) == [(3, True), (100, False), (197, False)]
    # 12 px in is outside the 8 px band and inside a 15 px one (with a moving camera the band
    # also grows by the frame's motion)
    det[0, 0] = 12.0
    assert confirmed(edge_confidence=0.8)[0] == (12, False)
    assert confirmed(edge_confidence=0.8, edge_band_px=15.0)[0] == (12, True)
    with pytest.raises(ConfigError, match="edge_confidence"):
        Tracker(edge_confidence=2.0)
