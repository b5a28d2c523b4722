"""The operating threshold: sweep counts against hand-counted cases, and the choice rules."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.evaluation.calibration import score_detections
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.operating_point import ThresholdScore, choose_threshold, threshold_sweep


def frame(gt, pred, name="s", t=1) -> Frame:
    return Frame(name, t, np.asarray(gt, float).reshape(-1, 2), np.asarray(pred, float).reshape(-1, 3))


def test_sweep_counts_by_hand() -> None:
    # frame 1: two people; a true point at 0.9, a false one at 0.3, a true one at 0.25
    # frame 2: nobody; false points at 0.5 and 0.1
    frames = [
        frame([[10, 10], [50, 50]], [[11, 10, 0.9], [90, 90, 0.3], [50, 52, 0.25]], t=1),
        frame([], [[20, 20, 0.5], [70, 30, 0.1]], t=2),
    ]
    rows = threshold_sweep(frames, [0.4, 0.2, 0.0], radius=5)
    assert [r.threshold for r in rows] == [0.0, 0.2, 0.4]
    assert [(r.tp, r.fp, r.fn) for r in rows] == [(2, 3, 0), (2, 2, 0), (1, 1, 1)]
    assert rows[0].precision == pytest.approx(2 / 5) and rows[2].recall == pytest.approx(0.5)
    assert [r.points_per_frame for r in rows] == [2.5, 2.0, 1.0]
    assert rows[1].f1 == pytest.approx(4 / 6)


def test_sweep_equals_extracting_at_each_threshold() -> None:
    """The prefix shortcut gives what filtering the points and matching them again gives."""
    rng = np.random.default_rng(0)
    frames = []
    for t in range(6):
        gt = rng.uniform(0, 100, (12, 2))
        pts = np.vstack([gt + rng.normal(0, 4, gt.shape), rng.uniform(0, 100, (8, 2))])
        pred = np.column_stack([pts, rng.uniform(0, 1, len(pts))])
        frames.append(frame(gt, pred, t=t))
    levels = [0.1, 0.3, 0.5, 0.7]
    for row, level in zip(threshold_sweep(frames, levels, radius=6), levels, strict=True):
        kept = [frame(f.gt, f.pred[f.pred[:, 2] >= level], t=f.frame) for f in frames]
        direct = score_detections(kept, 6.0, by_sequence=False)
        assert (row.recall, row.precision) == pytest.approx((direct.recall, direct.precision))


def score(t, recall, precision, f1=0.0) -> ThresholdScore:
    return ThresholdScore(t, 0, 0, 0, recall, precision, f1, 0.0)


def test_balanced_rule_takes_the_best_worst_set() -> None:
    sweeps = {
        "small": [score(0.2, 0.9, 0.6), score(0.3, 0.85, 0.8), score(0.4, 0.7, 0.9)],
        "hd": [score(0.2, 0.95, 0.3), score(0.3, 0.9, 0.6), score(0.4, 0.8, 0.75)],
    }
    # worst min(recall, precision) per threshold: 0.3, 0.6, 0.7 -> 0.4
    assert choose_threshold(sweeps) == 0.4
    sweeps["small"][2] = score(0.4, 0.5, 0.9)  # now 0.3, 0.6, 0.5 -> 0.3
    assert choose_threshold(sweeps, "balanced") == 0.3


def test_f1_rule_and_ties_go_to_the_lower_threshold() -> None:
    sweeps = {"a": [score(0.2, 0, 0, 0.5), score(0.3, 0, 0, 0.7), score(0.4, 0, 0, 0.7)]}
    assert choose_threshold(sweeps, "f1") == 0.3
    assert choose_threshold(sweeps, "balanced") == 0.3  # min(R, P) ties: the higher F1, then lower


def test_balanced_rule_breaks_a_recall_bound_tie_by_f1() -> None:
    # recall binds at both thresholds; the higher one only removes false points
    sweeps = {"a": [score(0.2, 0.6, 0.7, 0.65), score(0.5, 0.6, 0.95, 0.74)]}
    assert choose_threshold(sweeps) == 0.5


def test_bad_input_is_named() -> None:
    with pytest.raises(ConfigError, match="threshold 1.5"):
        threshold_sweep([frame([], [])], [0.2, 1.5])
    with pytest.raises(ConfigError, match="rule 'best'"):
        choose_threshold({"a": [score(0.2, 1, 1)]}, "best")
    with pytest.raises(ConfigError, match="same thresholds"):
        choose_threshold({"a": [score(0.2, 1, 1)], "b": [score(0.3, 1, 1)]})


def test_support_sweep_and_the_operating_point_by_hand() -> None:
    from dotloc.evaluation.operating_point import choose_operating_point, support_sweep

    # a crowd: a confident person (0.8) and two weak ones (0.3, 0.25) within 15 px of it;
    # an isolated thing at 0.35 far from everybody; one isolated weak person at 0.3
    frames = [
        frame(
            [[10, 10], [22, 10], [10, 24], [200, 200]],
            [[10, 10, 0.8], [22, 11, 0.3], [10, 23, 0.25], [100, 100, 0.35], [200, 201, 0.3]],
        )
    ]
    plain = threshold_sweep(frames, [0.2, 0.3], radius=5)
    assert [(r.tp, r.fp, r.fn) for r in plain] == [(4, 1, 0), (3, 1, 1)]
    supported = support_sweep(frames, [0.2, 0.3, 0.6], 0.5, 15.0, radius=5)
    # 0.6 is not below the isolated threshold: not swept; the isolated thing and the isolated
    # weak person go, the crowd's weak people stay
    assert [r.threshold for r in supported] == [0.2, 0.3]
    assert [(r.tp, r.fp, r.fn) for r in supported] == [(3, 0, 1), (2, 0, 2)]
    key, t = choose_operating_point({None: {"a": plain}, (0.5, 15.0): {"a": supported}})
    # min(R, P): plain 0.2 -> min(1, 0.8) = 0.8; support 0.2 -> min(0.75, 1) = 0.75
    assert (key, t) == (None, 0.2)
    key, t = choose_operating_point({None: {"a": plain[1:]}, (0.5, 15.0): {"a": supported}})
    assert (key, t) == ((0.5, 15.0), 0.2)  # plain 0.3 -> min(0.75, 0.75) ties; mean F1 decides
    with pytest.raises(ConfigError, match="isolated threshold 0.2: give thresholds below it"):
        support_sweep(frames, [0.3], 0.2, 15.0)
