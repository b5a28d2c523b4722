"""L-AP / L-mAP on hand-computed cases, perfect and empty predictions, thresholds, errors."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation import (
    DEFAULT_THRESHOLDS,
    STRICT_RELATIVE_FRACTIONS,
    Frame,
    evaluate_lap,
    lap_table,
    toolkit_relative_fractions,
    voc_ap,
)


def two_frames() -> list[Frame]:
    """Frame 0: GT g1 (100, 100), g2 (200, 100); predictions p1 (101, 100, .9) 1 px from g1,
    p2 (150, 100, .8) 50 px from everything, p3 (203, 104, .7) 5 px from g2.
    Frame 1: GT g3 (50, 50); prediction p4 (50, 52, .85) 2 px from g3."""
    return [
        Frame(0, 0, [[100, 100], [200, 100]], [[101, 100, 0.9], [150, 100, 0.8], [203, 104, 0.7]]),
        Frame(0, 1, [[50, 50]], [[50, 52, 0.85]]),
    ]


def test_hand_computed_two_frames() -> None:
    # Pooled ranking p1 (.9), p4 (.85), p2 (.8), p3 (.7); 3 GT points.
    # tau = 10: TP TP FP TP -> precision 1, 1, 2/3, 3/4; recall 1/3, 2/3, 2/3, 1.
    #   interpolated precision 1, 1, .75, .75 -> AP = 1/3 + 1/3 + 1/3 * .75 = 0.91667.
    # tau = 3 and tau = 2 (p4 exactly 2 px away counts): TP TP FP FP -> AP = 2/3.
    # tau = 1 (p1 exactly 1 px away counts): TP FP FP FP -> AP = 1/3.
    r = evaluate_lap(two_frames(), thresholds=(1, 2, 3, 10))
    assert r.ap[10] == pytest.approx(100 * 11 / 12)
    assert r.ap[3] == pytest.approx(100 * 2 / 3)
    assert r.ap[2] == pytest.approx(100 * 2 / 3)
    assert r.ap[1] == pytest.approx(100 / 3)
    assert r.lmap == pytest.approx((100 * 11 / 12 + 200 * 2 / 3 + 100 / 3) / 4)
    assert (r.n_gt, r.n_pred, r.n_frames) == (3, 4, 2)
    strict = evaluate_lap(two_frames(), thresholds=(1, 2, 3, 10), mode="strict")
    assert strict.ap == pytest.approx(r.ap)


def test_perfect_predictions_score_100_everywhere() -> None:
    rng = np.random.default_rng(0)
    frames = []
    for k in range(4):
        gt = rng.uniform(10, 500, (30, 2))
        pred = np.column_stack([gt, rng.uniform(0.1, 1.0, 30)])
        frames.append(Frame(k % 2, k, gt, pred))
    for mode in ("toolkit", "strict"):
        r = evaluate_lap(frames, mode=mode)
        assert r.thresholds == DEFAULT_THRESHOLDS
        assert all(v == pytest.approx(100.0) for v in r.ap.values())
        assert r.lmap == pytest.approx(100.0)


def test_no_predictions_score_0() -> None:
    frames = [Frame(0, k, [[50.0, 60.0], [70.0, 80.0]], np.zeros((0, 3))) for k in range(3)]
    for mode in ("toolkit", "strict"):
        r = evaluate_lap(frames, mode=mode)
        assert r.lmap == 0.0 and all(v == 0.0 for v in r.ap.values())
        assert r.n_pred == 0
    assert evaluate_lap([], mode="strict").lmap == 0.0


def test_all_false_positives_score_0() -> None:
    frames = [Frame(0, 0, [[50.0, 50.0]], [[500.0, 500.0, 0.9], [300.0, 50.0, 0.4]])]
    assert evaluate_lap(frames).lmap == 0.0


def test_huge_threshold_matches_everything_in_the_frame() -> None:
    frames = [
        Frame(0, 0, [[10.0, 10.0], [3000.0, 2000.0]], [[3000.0, 10.0, 0.9], [10.0, 2000.0, 0.8]])
    ]
    assert evaluate_lap(frames, thresholds=(1e300,)).ap_at(1e300) == pytest.approx(100.0)
    # each detection is 1990 px from its nearest GT point
    assert evaluate_lap(frames, thresholds=(1989,)).ap_at(1989) == 0.0
    assert evaluate_lap(frames, thresholds=(1990,)).ap_at(1990) == pytest.approx(100.0)


def test_voc_ap_interpolates_from_the_right() -> None:
    # recall .5 at precision .5, then recall 1 at precision 2/3: the first step takes 2/3.
    assert voc_ap(np.array([0.5, 1.0]), np.array([0.5, 2 / 3])) == pytest.approx(2 / 3)
    assert voc_ap(np.array([]), np.array([])) == 0.0


def test_per_sequence_breakdown() -> None:
    frames = [*two_frames(), Frame(1, 0, [[10.0, 20.0]], [[500.0, 500.0, 0.3]])]
    r = evaluate_lap(frames, thresholds=(10,), per_sequence=True)
    assert r.sequences[0].ap[10] == pytest.approx(100 * 11 / 12)
    assert r.sequences[1].ap[10] == 0.0
    assert (r.sequences[1].n_gt, r.sequences[1].n_pred) == (1, 1)
    assert r.n_gt == 4 and r.n_gt_total == 4


def test_relative_thresholds_are_fractions_of_the_shorter_side() -> None:
    frames = [
        Frame(0, k, f.gt, f.pred, image_size=(3000, 1000)) for k, f in enumerate(two_frames())
    ]
    rel = evaluate_lap(frames, thresholds=(0.001, 0.003, 0.01), relative=True)
    absolute = evaluate_lap(frames, thresholds=(1, 3, 10))
    assert list(rel.ap.values()) == pytest.approx(list(absolute.ap.values()))
    with pytest.raises(DataError, match="image size"):
        evaluate_lap(two_frames(), relative=True)


def test_relative_defaults_follow_the_toolkit() -> None:
    # The toolkit's range stops at 3.1 % of the longer side: 11 values up to 5.5 % for 16:9.
    assert toolkit_relative_fractions((3840, 2160)) == tuple(
        round(0.005 * k, 6) for k in range(1, 12)
    )
    assert toolkit_relative_fractions((1920, 1080)) == toolkit_relative_fractions((3840, 2160))
    assert toolkit_relative_fractions((1000, 1000)) == (0.005, 0.01, 0.015, 0.02, 0.025, 0.03)
    assert len(STRICT_RELATIVE_FRACTIONS) == 11
    assert STRICT_RELATIVE_FRACTIONS[0] == 0.005 and STRICT_RELATIVE_FRACTIONS[-1] == 0.03
    frames = [Frame(0, 0, [[100.0, 100.0]], [[100.0, 100.0, 1.0]], image_size=(1920, 1080))]
    assert evaluate_lap(frames, relative=True).thresholds == toolkit_relative_fractions(
        (1920, 1080)
    )
    assert (
        evaluate_lap(frames, relative=True, mode="strict").thresholds == STRICT_RELATIVE_FRACTIONS
    )


def test_bad_arguments_raise_project_errors() -> None:
    with pytest.raises(ConfigError, match="mode"):
        evaluate_lap(two_frames(), mode="exact")
    with pytest.raises(ConfigError, match="threshold"):
        evaluate_lap(two_frames(), thresholds=())
    with pytest.raises(ConfigError, match=">= 0"):
        evaluate_lap(two_frames(), thresholds=(-1,))
    with pytest.raises(ConfigError, match="distinct"):
        evaluate_lap(two_frames(), thresholds=(5, 5.0))
    with pytest.raises(DataError, match="beyond"):
        Frame(0, 0, [[1e13, 0.0]], np.zeros((0, 3)))
    with pytest.raises(DataError, match="appears twice"):
        evaluate_lap([*two_frames(), two_frames()[0]])
    with pytest.raises(DataError, match="shape"):
        Frame(0, 0, [[1.0, 2.0, 3.0]], np.zeros((0, 3)))
    with pytest.raises(DataError, match="NaN or inf"):
        Frame(0, 0, np.zeros((0, 2)), [[1.0, np.nan, 0.5]])
    with pytest.raises(ConfigError, match="not evaluated"):
        evaluate_lap(two_frames(), thresholds=(5,)).ap_at(6)


def test_result_summary_and_table() -> None:
    r = evaluate_lap(two_frames())
    d = r.as_dict()
    assert d["ap"]["10"] == pytest.approx(r.ap[10]) and d["mode"] == "toolkit"
    table = lap_table({"ours": r})
    assert table.splitlines()[0] == "| method | L-mAP | L-AP@10 | L-AP@15 | L-AP@20 |"
    assert table.splitlines()[2].startswith(f"| ours | {r.lmap:.2f} |")
