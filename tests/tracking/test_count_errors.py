"""The count error in parts: false ids, split ids, people without an id of their own."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.tracking.count_errors import box_iou, count_breakdown, frame_owners
from dotloc.tracking.evaluate import evaluate_tracks, write_report
from dotloc.tracking.mot import TrackSet, read_gt_root
from dotloc.tracking.simulate import DetectionNoise, simulate_detections


def _rows(frames, pid, x, y, dx=0.0):
    return [[f, pid, x + dx * i, y, 1.0] for i, f in enumerate(frames)]


def test_box_iou_by_hand() -> None:
    # two 20 px boxes 6 px apart in x: overlap 14 x 20 = 280, union 800 - 280 = 520
    iou = box_iou(np.array([[0.0, 0.0]]), np.array([[6.0, 0.0], [8.0, 0.0], [30.0, 0.0]]))
    assert iou[0] == pytest.approx([280 / 520, 240 / 560, 0.0])


def test_frame_owners_one_to_one_at_the_clear_threshold() -> None:
    gt = np.array([[1, 4, 100.0, 100.0, 1], [1, 5, 200.0, 100.0, 1]])
    pred = np.array([[1, 1, 101.0, 100.0, 1], [1, 2, 102.0, 100.0, 1], [1, 3, 208.0, 100.0, 1]])
    # two points on person 4: the nearer gets them, the other is on nobody; 8 px is IoU 0.43
    assert frame_owners(gt, pred).tolist() == [4, -1, -1]
    assert frame_owners(gt, pred, threshold=0.4).tolist() == [4, -1, 5]


def test_hand_built_flight() -> None:
    """Person 1 is tracked as id 7 then id 8 (a split), person 2 as id 9, a false point as id 10;
    person 3, in view for one frame, is never tracked (lost); person 4's one frame is taken by
    id 11, which is mostly on person 5 (so 4 is lost too)."""
    gt = TrackSet("s", 4, _rows([1, 2, 3, 4], 1, 10, 10, dx=3) + _rows([1, 2, 3, 4], 2, 100, 100)
                  + _rows([2], 3, 200, 50) + _rows([4], 4, 300, 250) + _rows([1, 2, 3], 5, 300, 200))
    pred = TrackSet("s", 4, _rows([1, 2], 7, 10, 10, dx=3) + _rows([3, 4], 8, 16, 10, dx=3)
                    + _rows([1, 2, 3, 4], 9, 101, 100) + _rows([1, 2], 10, 450, 30)
                    + _rows([1, 2, 3], 11, 300, 200) + _rows([4], 11, 300, 250))
    b = count_breakdown(gt, pred)
    assert (b.gt_ids, b.pred_ids) == (5, 5)
    assert (b.false_ids, b.split_ids, b.lost_gt_ids) == (1, 1, 2)
    assert b.pred_ids - b.gt_ids == b.false_ids + b.split_ids - b.lost_gt_ids
    report = evaluate_tracks([gt], [pred])
    assert (report.metrics["false_ids"], report.metrics["split_ids"], report.metrics["lost_gt_ids"]) == (1, 1, 2)
    row = report.per_sequence[0]
    assert (row["false_ids"], row["split_ids"], row["lost_gt_ids"], row["count_error"]) == (1, 1, 2, 0)


def test_parts_add_up_on_a_noisy_tracker_and_vanish_for_the_truth(upcount_track_sample, tmp_path) -> None:
    gt = read_gt_root(upcount_track_sample)
    truth = evaluate_tracks(gt, gt).metrics
    assert (truth["false_ids"], truth["split_ids"], truth["lost_gt_ids"]) == (0, 0, 0)
    # every detection its own id: each person is split into as many ids as frames they are seen
    g = gt[0]
    dets = simulate_detections(g, (3840, 2160), DetectionNoise(miss=0.2, false_positives=1.0, jitter=1.0, seed=3))
    rows = [[t + 1, 1000 * (t + 1) + k, d[0], d[1], d[2]] for t, frame in enumerate(dets) for k, d in enumerate(frame)]
    pred = TrackSet(g.name, g.length, rows)
    b = count_breakdown(g, pred)
    assert b.pred_ids - b.gt_ids == b.false_ids + b.split_ids - b.lost_gt_ids
    assert b.split_ids > 10 * b.gt_ids and b.false_ids > 0
    paths = write_report(evaluate_tracks([g], [pred]), tmp_path)
    header = paths["per_sequence_csv"].read_text().splitlines()[0].split(",")
    assert {"false_ids", "split_ids", "lost_gt_ids"} <= set(header)
