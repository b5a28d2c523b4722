"""Counting errors (MAE, RMSE, nMAE per image /(gt+1)) and precision / recall / F1 at a radius."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dotloc.errors import ConfigError, DataError
from dotloc.evaluation import (
    Frame,
    MatchCounts,
    count_errors,
    count_errors_by_sequence,
    frame_count_errors,
    frame_match_counts,
    match_counts,
    match_counts_by_sequence,
)


def test_count_errors_by_hand() -> None:
    # errors 2, 0, 3 on true counts 3, 0, 5: MAE 5/3, RMSE sqrt(13/3), nMAE (2/4 + 0 + 3/6) / 3
    e = count_errors([5, 0, 2], [3, 0, 5])
    assert e.mae == pytest.approx(5 / 3)
    assert e.rmse == pytest.approx(math.sqrt(13 / 3))
    assert e.nmae == pytest.approx((0.5 + 0.0 + 0.5) / 3)
    assert e.n_images == 3
    assert math.isnan(count_errors([], []).mae)
    with pytest.raises(DataError, match="pair up"):
        count_errors([1, 2], [1])


def test_nmae_per_image_is_not_the_flight_level_tr_nmae() -> None:
    # the same counts, 3 predicted against 2 true and 0 against 0: per image /(gt+1) gives
    # (1/3 + 0) / 2; per flight /gt (Tr-nMAE) gives 1/2 and leaves the empty flight out
    from dotloc.evaluation.scores import lookup
    from dotloc.tracking.counts import flight_count_metrics

    assert count_errors([3, 0], [2, 0]).nmae == pytest.approx(1 / 6)
    assert flight_count_metrics([2, 0], [3, 0], [10, 10])["tr_nmae"] == pytest.approx(0.5)
    assert lookup("nmae").title() == "nMAE (per image, /(gt+1))"
    assert lookup("tr_nmae") is None  # no metric of the image scores goes by the flight name


def test_count_errors_do_not_depend_on_the_order_of_images() -> None:
    # per-image relative errors whose float sum changes with the order of summation
    rng = np.random.default_rng(0)
    gt = rng.integers(0, 40, 101)
    pred = gt + rng.integers(-9, 10, 101)
    first = count_errors(pred, gt)
    rel = np.abs(pred - gt) / (gt + 1.0)
    assert first.nmae == math.fsum(rel.tolist()) / 101  # exactly rounded, then divided
    for seed in range(20):
        order = np.random.default_rng(seed).permutation(101)
        assert count_errors(pred[order], gt[order]) == first


def test_frame_counts_per_image_and_per_sequence() -> None:
    frames = [
        Frame("a", 0, [[1, 1], [2, 2]], [[1, 1, 0.9]]),
        Frame("a", 1, [], [[5, 5, 0.2]]),
        Frame("b", 0, [[3, 3]], [[3, 3, 0.8], [9, 9, 0.1]]),
    ]
    assert frame_count_errors(frames).mae == pytest.approx(1.0)
    assert frame_count_errors(frames, min_confidence=0.5).mae == pytest.approx(1 / 3)
    per_seq = count_errors_by_sequence(frames)
    assert list(per_seq) == ["a", "b"]
    assert per_seq["a"].mae == pytest.approx(1.0) and per_seq["a"].nmae == pytest.approx(
        (1 / 3 + 1) / 2
    )
    assert per_seq["b"].rmse == pytest.approx(1.0)


def test_greedy_takes_closest_pairs_first() -> None:
    # p0 is 1 px from g0 and 3 px from g1; p1 is 2 px from g0 and 6 px from g1.
    # Closest first: (p0, g0) at 1 px, then p1 has only g1 at 6 px > radius 5 -> 1 TP.
    gt = np.array([[0.0, 0.0], [4.0, 0.0]])
    pred = np.array([[1.0, 0.0, 0.9], [-2.0, 0.0, 0.8]])
    c = match_counts(pred, gt, radius=5)
    assert (c.tp, c.fp, c.fn) == (1, 1, 1)
    assert c.precision == 0.5 and c.recall == 0.5 and c.f1 == 0.5
    assert match_counts(pred, gt, radius=6).tp == 2
    # inclusive radius, one-to-one
    assert match_counts([[3.0, 4.0, 1.0], [3.0, 4.0, 0.5]], [[0.0, 0.0]], radius=5) == MatchCounts(
        1, 1, 0
    )


def test_empty_cases() -> None:
    assert match_counts(np.zeros((0, 3)), np.zeros((0, 2))) == MatchCounts(0, 0, 0)
    assert (
        MatchCounts().f1 == 1.0 and MatchCounts().precision == 1.0 and MatchCounts().recall == 1.0
    )
    none_found = match_counts(np.zeros((0, 3)), [[1.0, 1.0]])
    assert (
        none_found == MatchCounts(0, 0, 1) and none_found.precision == 0.0 and none_found.f1 == 0.0
    )
    only_fp = match_counts([[1.0, 1.0, 0.5]], np.zeros((0, 2)))
    assert only_fp == MatchCounts(0, 1, 0) and only_fp.recall == 0.0
    with pytest.raises(ConfigError, match="radius"):
        match_counts(np.zeros((0, 3)), np.zeros((0, 2)), radius=-1)


def test_pooled_and_per_sequence_f1() -> None:
    frames = [
        Frame(1, 0, [[10, 10], [50, 50]], [[11, 10, 0.9], [80, 80, 0.8]]),
        Frame(2, 0, [[10, 10]], [[10, 13, 0.9]]),
    ]
    pooled = frame_match_counts(frames, radius=5)
    assert pooled == MatchCounts(2, 1, 1)
    assert pooled.f1 == pytest.approx(4 / 6)
    assert frame_match_counts(frames, radius=5, min_confidence=0.85) == MatchCounts(2, 0, 1)
    per_seq = match_counts_by_sequence(frames, radius=2)
    assert per_seq[1] == MatchCounts(1, 1, 1) and per_seq[2] == MatchCounts(0, 1, 1)
