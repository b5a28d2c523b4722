"""dotloc.evaluation.calibration: TP / FP at a radius, AUROC, ECE, reliability, intervals."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.bootstrap import Resampling
from dotloc.evaluation.calibration import (
    calibration_error,
    confidence_auroc,
    reliability_table,
    score_detections,
    true_positives,
)
from dotloc.evaluation.frames import Frame

GT3 = np.array([[0.0, 0.0], [100.0, 0.0], [200.0, 0.0]])
PRED4 = np.array([[3.0, 0.0, 0.9], [104.0, 0.0, 0.8], [50.0, 50.0, 0.7], [300.0, 0.0, 0.6]])


def test_three_people_four_points_two_within_the_radius() -> None:
    assert true_positives(PRED4, GT3, 10.0).tolist() == [True, True, False, False]
    s = score_detections([Frame(0, 0, GT3, PRED4)], radius=10.0)
    assert (s.counts.tp, s.counts.fp, s.counts.fn) == (2, 2, 1)
    assert s.recall == pytest.approx(2 / 3)
    assert s.precision == pytest.approx(2 / 4)
    assert s.f1 == pytest.approx(4 / 7)
    assert s.points_per_frame == 4.0 and s.people_per_frame == 3.0
    assert s.auroc == 1.0  # both TPs (0.9, 0.8) above both FPs (0.7, 0.6)


def test_a_point_at_exactly_the_radius_counts() -> None:
    gt = np.array([[0.0, 0.0]])
    assert true_positives(np.array([[10.0, 0.0, 0.5]]), gt, 10.0).tolist() == [True]
    assert true_positives(np.array([[6.0, 8.0, 0.5]]), gt, 10.0).tolist() == [True]
    assert true_positives(np.array([[10.001, 0.0, 0.5]]), gt, 10.0).tolist() == [False]


def test_two_points_on_one_person_count_once_the_more_confident_wins() -> None:
    gt = np.array([[0.0, 0.0]])
    pred = np.array([[1.0, 0.0, 0.5], [2.0, 0.0, 0.9]])
    assert true_positives(pred, gt, 10.0).tolist() == [False, True]  # farther but more confident
    s = score_detections([Frame(0, 0, gt, pred)], radius=10.0)
    assert (s.counts.tp, s.counts.fp, s.counts.fn) == (1, 1, 0)


def test_matching_is_confidence_first_not_closest_first() -> None:
    # A (0.9) takes its closest person g1; B (0.5) reaches only g1 and stays false, although
    # matching closest pairs first would pair B-g1 (4 px) and A-g2 (7 px).
    gt = np.array([[0.0, 0.0], [12.0, 0.0]])
    pred = np.array([[5.0, 0.0, 0.9], [-4.0, 0.0, 0.5]])
    assert true_positives(pred, gt, 10.0).tolist() == [True, False]


def test_equal_confidences_go_to_the_closer_pair() -> None:
    gt = np.array([[0.0, 0.0]])
    pred = np.array([[6.0, 0.0, 0.7], [2.0, 0.0, 0.7]])
    assert true_positives(pred, gt, 10.0).tolist() == [False, True]


def test_auroc_one_when_true_points_are_more_confident_zero_reversed() -> None:
    conf = np.array([0.9, 0.8, 0.3, 0.2])
    assert confidence_auroc(conf, np.array([True, True, False, False])) == pytest.approx(1.0)
    assert confidence_auroc(conf, np.array([False, False, True, True])) == pytest.approx(0.0)
    # one TP (0.8) among FPs 0.9 and 0.3: above one of two -> 0.5
    assert confidence_auroc(
        np.array([0.9, 0.8, 0.3]), np.array([False, True, False])
    ) == pytest.approx(0.5)


def test_auroc_undefined_without_both_classes() -> None:
    assert confidence_auroc(np.array([0.9, 0.1]), np.array([True, True])) is None
    assert confidence_auroc(np.array([0.9, 0.1]), np.array([False, False])) is None
    assert confidence_auroc(np.zeros(0), np.zeros(0, bool)) is None


def test_ece_and_reliability_on_a_hand_computed_case() -> None:
    # bin [0.9, 1): 0.95, 0.95, half true -> |0.5 - 0.95| * 2/4 = 0.225
    # bin [0.2, 0.3): 0.25, 0.25, none true -> |0 - 0.25| * 2/4 = 0.125
    conf = np.array([0.95, 0.95, 0.25, 0.25])
    true = np.array([True, False, False, False])
    assert calibration_error(conf, true, 10) == pytest.approx(0.35)
    table = reliability_table(conf, true, 10)
    assert len(table) == 10
    assert [b.count for b in table] == [0, 0, 2, 0, 0, 0, 0, 0, 0, 2]
    assert table[9].mean_confidence == pytest.approx(0.95) and table[9].fraction_true == 0.5
    assert table[2].low == pytest.approx(0.2) and table[2].high == pytest.approx(0.3)
    assert table[2].fraction_true == 0.0 and table[0].mean_confidence is None
    ece = sum(b.count / 4 * abs(b.fraction_true - b.mean_confidence) for b in table if b.count)
    assert ece == pytest.approx(0.35)


def test_a_confidence_of_one_joins_the_last_bin() -> None:
    table = reliability_table(np.array([1.0, 0.0]), np.array([True, False]), 10)
    assert table[9].count == 1 and table[0].count == 1
    assert calibration_error(np.array([1.0, 0.0]), np.array([True, False]), 10) == 0.0


def test_confidences_outside_zero_one_have_no_ece() -> None:
    conf, true = np.array([1.7, 0.4]), np.array([True, False])
    assert calibration_error(conf, true) is None and reliability_table(conf, true) == ()
    assert confidence_auroc(conf, true) == pytest.approx(1.0)  # ranks still separate


def test_edge_cases_have_defined_values() -> None:
    none = score_detections([])
    assert none.n_frames == 0 and none.points_per_frame == 0.0
    assert none.auroc is None and none.ece is None and none.reliability == ()
    empty = score_detections([Frame(0, 0, np.zeros((0, 2)), np.zeros((0, 3)))])
    assert empty.recall == 1.0 and empty.precision == 1.0 and empty.f1 == 1.0
    assert empty.auroc is None and empty.ece is None
    no_gt = score_detections([Frame(0, 0, np.zeros((0, 2)), [[5.0, 5.0, 0.6]])])
    assert (no_gt.recall, no_gt.precision) == (0.0, 0.0)
    assert no_gt.auroc is None and no_gt.ece == pytest.approx(0.6)  # all false at 0.6
    no_pred = score_detections([Frame(0, 0, GT3, np.zeros((0, 3)))])
    assert (no_pred.recall, no_pred.precision, no_pred.counts.fn) == (0.0, 0.0, 3)
    all_tp = score_detections([Frame(0, 0, GT3[:1], [[0.0, 0.0, 0.8]])])
    assert all_tp.precision == 1.0 and all_tp.auroc is None
    assert all_tp.ece == pytest.approx(0.2)


def test_pooled_over_frames_and_per_sequence() -> None:
    frames = [
        Frame("b", 1, GT3, PRED4),  # 2 TP, 2 FP, 1 FN
        Frame("a", 1, GT3[:1], [[0.0, 1.0, 0.9]]),  # 1 TP
        Frame("a", 2, GT3[:2], np.zeros((0, 3))),  # 2 FN
    ]
    s = score_detections(frames, radius=10.0)
    assert (s.counts.tp, s.counts.fp, s.counts.fn) == (3, 2, 3)
    assert s.n_frames == 3
    assert s.points_per_frame == pytest.approx(5 / 3) and s.people_per_frame == 2.0
    assert list(s.per_sequence) == ["a", "b"]
    a = s.per_sequence["a"]
    assert (a.n_frames, a.recall, a.precision) == (2, pytest.approx(1 / 3), 1.0)
    assert s.per_sequence["b"].recall == pytest.approx(2 / 3)
    assert not score_detections(frames, by_sequence=False).per_sequence


GT3_PRED = np.column_stack([GT3, [0.9, 0.8, 0.7]])


def test_sequence_intervals() -> None:
    boot = Resampling(n_boot=200, seed=1)
    # two sequences with the same rates: every resample gives them, the interval is a point
    same = [Frame(k, 0, GT3, PRED4) for k in range(2)]
    s = score_detections(same, radius=10.0, resampling=boot)
    assert (s.recall_ci.low, s.recall_ci.high) == pytest.approx((2 / 3, 2 / 3))
    assert (s.precision_ci.low, s.precision_ci.high) == pytest.approx((0.5, 0.5))
    assert s.recall_ci.unit == "sequence" and s.recall_ci.n_units == 2
    # one sequence finds everyone, one no one: a resample of the first twice has recall 1, of
    # the second twice recall 0 and (nothing predicted, people missed) precision 0
    mixed = [Frame(0, 0, GT3, GT3_PRED), Frame(1, 0, GT3, np.zeros((0, 3)))]
    m = score_detections(mixed, radius=10.0, resampling=boot)
    assert m.recall == 0.5 and m.recall_ci.estimate == 0.5 and m.precision == 1.0
    assert (m.recall_ci.low, m.recall_ci.high) == (0.0, 1.0)  # each end drawn ~50 times in 200
    assert (m.precision_ci.low, m.precision_ci.high) == (0.0, 1.0)
    assert score_detections(mixed).recall_ci is None


def test_bad_options_and_duplicate_frames() -> None:
    with pytest.raises(ConfigError, match="radius must be >= 0"):
        score_detections([], radius=-1.0)
    with pytest.raises(ConfigError, match="n_bins must be >= 1"):
        score_detections([], n_bins=0)
    with pytest.raises(DataError, match="appears twice"):
        score_detections([Frame(0, 0, GT3, PRED4), Frame(0, 0, GT3, PRED4)])


def test_as_dict_is_json() -> None:
    s = score_detections(
        [Frame("f1", 1, GT3, PRED4)], radius=10.0, resampling=Resampling(n_boot=20)
    )
    d = json.loads(json.dumps(s.as_dict()))
    assert d["recall"] == pytest.approx(2 / 3) and d["tp"] == 2 and d["radius"] == 10.0
    assert d["recall_ci95"]["ci"] == pytest.approx([2 / 3, 2 / 3])
    assert len(d["reliability"]) == 10 and d["reliability"][9]["count"] == 1
    assert d["per_sequence"]["f1"]["precision"] == 0.5 and d["auroc"] == 1.0
