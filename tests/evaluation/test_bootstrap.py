"""Bootstrap intervals of L-mAP and paired differences: exact re-weighting, known spreads."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.bootstrap import (
    MIN_SEQUENCES,
    choose_unit,
    lmap_interval,
    paired_difference,
    weighted_lmap,
)
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import evaluate_lap, rank_matches


def _random_frames(rng: np.random.Generator, n_seq: int = 4, n_frames: int = 3) -> list[Frame]:
    """Frames with GT and noisy predictions (some misses, some false positives), distinct scores."""
    frames = []
    for s in range(n_seq):
        for f in range(n_frames):
            gt = rng.uniform(20, 200, size=(rng.integers(0, 8), 2))
            keep = gt[rng.random(len(gt)) < 0.8]  # 20 % missed
            pred = np.concatenate([keep + rng.normal(0, 4, keep.shape), rng.uniform(20, 200, (rng.integers(0, 4), 2))])
            conf = rng.random(len(pred))
            frames.append(Frame(s, f, gt, np.column_stack([pred, conf]) if len(pred) else np.zeros((0, 3))))
    return frames


@pytest.mark.parametrize("mode", ["toolkit", "strict"])
def test_unit_weights_give_the_evaluation(mode: str) -> None:
    frames = _random_frames(np.random.default_rng(0))
    ranked = rank_matches(frames, mode=mode)
    value = weighted_lmap(ranked, np.ones((1, len(ranked.evaluated))))[0]
    assert value == pytest.approx(evaluate_lap(frames, mode=mode).lmap, abs=1e-9)


def test_strict_ties_are_one_operating_point() -> None:
    # two detections of equal score, one TP one FP, in either order: the same AP
    gt = np.array([[50.0, 50.0]])
    frames = [Frame(0, 0, gt, np.array([[50.0, 50.0, 0.5], [150.0, 150.0, 0.5]]))]
    ranked = rank_matches(frames, thresholds=[5], mode="strict")
    assert weighted_lmap(ranked, np.ones((1, 1)))[0] == pytest.approx(evaluate_lap(frames, [5], "strict").lmap)
    assert evaluate_lap(frames, [5], "strict").lmap == pytest.approx(50.0)


@pytest.mark.parametrize("mode", ["toolkit", "strict"])
def test_integer_weights_equal_the_duplicated_set(mode: str) -> None:
    rng = np.random.default_rng(1)
    frames = _random_frames(rng)
    ranked = rank_matches(frames, mode=mode)
    counts = rng.integers(0, 3, size=len(ranked.evaluated))
    duplicated = [
        Frame(f.sequence, f"{f.frame}-{copy}", f.gt, f.pred)
        for f, c in zip(ranked.evaluated, counts, strict=True)
        for copy in range(c)
    ]
    expected = evaluate_lap(duplicated, mode=mode).lmap
    assert weighted_lmap(ranked, counts[None].astype(float))[0] == pytest.approx(expected, abs=1e-9)


def _perfect_or_blind(n_seq: int, perfect: set[int]) -> list[Frame]:
    gt = np.array([[40.0, 40.0], [120.0, 80.0]])
    out = []
    for s in range(n_seq):
        pred = np.column_stack([gt, [0.9 - 0.01 * s, 0.8 - 0.01 * s]]) if s in perfect else np.array([[300.0, 300.0, 0.95 - 0.01 * s]])
        out.append(Frame(s, 0, gt, pred))
    return out


def test_no_spread_gives_a_zero_width_interval() -> None:
    frames = _perfect_or_blind(12, perfect=set(range(12)))
    ci = lmap_interval(frames, thresholds=[5, 10], n_boot=200)
    assert (ci.estimate, ci.low, ci.high) == (pytest.approx(100.0), pytest.approx(100.0), pytest.approx(100.0))
    assert ci.unit == "sequence" and ci.n_units == 12


def test_interval_covers_the_estimate_and_narrows_with_more_sequences() -> None:
    small = lmap_interval(_perfect_or_blind(12, set(range(0, 12, 2))), thresholds=[5], n_boot=400, seed=1)
    large = lmap_interval(_perfect_or_blind(96, set(range(0, 96, 2))), thresholds=[5], n_boot=400, seed=1)
    for ci in (small, large):
        assert ci.low < ci.estimate < ci.high
    assert (large.high - large.low) < 0.6 * (small.high - small.low)  # ~ 1/sqrt(8) in theory
    assert lmap_interval(_perfect_or_blind(12, {0}), thresholds=[5], n_boot=50, seed=3) == lmap_interval(
        _perfect_or_blind(12, {0}), thresholds=[5], n_boot=50, seed=3
    )  # seeded


def test_unit_choice() -> None:
    few = _perfect_or_blind(MIN_SEQUENCES - 1, set())
    assert choose_unit(few) == "frame" and choose_unit(few, "sequence") == "sequence"
    assert choose_unit(_perfect_or_blind(MIN_SEQUENCES, set())) == "sequence"
    assert lmap_interval(few, thresholds=[5], n_boot=10).unit == "frame"


def test_paired_difference_of_identical_runs_is_zero() -> None:
    frames = _random_frames(np.random.default_rng(2), n_seq=12)
    d = paired_difference([frames, frames], [frames], n_boot=100)
    assert (d.estimate, d.low, d.high) == (pytest.approx(0.0), pytest.approx(0.0), pytest.approx(0.0))


def test_paired_difference_sign_and_pooling() -> None:
    good = _perfect_or_blind(12, set(range(12)))
    half = _perfect_or_blind(12, set(range(0, 12, 2)))
    d = paired_difference([good], [half], thresholds=[5], n_boot=300)
    expected = evaluate_lap(good, [5]).lmap - evaluate_lap(half, [5]).lmap
    assert d.estimate == pytest.approx(expected) and d.low > 0  # significant
    pooled = paired_difference([good, half], [half], thresholds=[5], n_boot=300)
    assert pooled.estimate == pytest.approx(expected / 2)  # mean over the two seeds of side a


def test_errors() -> None:
    frames = _perfect_or_blind(3, set())
    with pytest.raises(ConfigError, match="n_boot"):
        lmap_interval(frames, n_boot=0)
    with pytest.raises(ConfigError, match="level"):
        lmap_interval(frames, level=95)
    with pytest.raises(ConfigError, match="unit"):
        lmap_interval(frames, unit="image")
    with pytest.raises(DataError, match="same frames"):
        paired_difference([frames], [frames[:2]])


@pytest.mark.parametrize("mode", ["toolkit", "strict"])
def test_replicates_by_units_equal_frame_weights(mode: str) -> None:
    from dotloc.evaluation.bootstrap import _replicates, _unit_index

    frames = _random_frames(np.random.default_rng(5), n_seq=6)
    ranked = rank_matches(frames, mode=mode)
    keys, unit_of_frame = _unit_index(ranked, "sequence")
    counts = np.random.default_rng(6).integers(0, 3, size=(300, len(keys))).astype(float)
    expected = weighted_lmap(ranked, counts[:, unit_of_frame])
    np.testing.assert_allclose(_replicates(ranked, unit_of_frame, counts), expected, atol=1e-9)
