"""Property tests: the vectorised evaluator equals a literal loop, AP bounds, row-order invariance,
and garbage in gives the project's DataError, never another exception."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from dotloc.errors import DataError
from dotloc.evaluation import Frame, evaluate_lap, sequential_matching
from dotloc.evaluation.sequential_matching import sequential_greedy_match

from .naive_lap import naive_lap

THRESHOLDS = (1, 2, 2.5, 5, 10, 25)
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def frame_sets(draw, distinct_conf: bool = False) -> list[Frame]:
    """1-3 sequences of 1-3 frames, 0-6 GT points and 0-7 detections each, on a small integer
    grid (so that border clamps and equal distances happen), confidences with or without ties."""
    coord = st.integers(-2, 40).map(float)
    frames = []
    n_seq = draw(st.integers(1, 3))
    conf_pool = iter(
        np.random.default_rng(draw(st.integers(0, 2**16))).permutation(1000) / 1000 + 1e-3
    )
    for s in range(n_seq):
        for f in draw(st.lists(st.integers(0, 5), min_size=1, max_size=3, unique=True)):
            gt = draw(st.lists(st.tuples(coord, coord), max_size=6))
            n_pred = draw(st.integers(0, 7))
            xy = draw(st.lists(st.tuples(coord, coord), min_size=n_pred, max_size=n_pred))
            if distinct_conf:
                conf = [float(next(conf_pool)) for _ in range(n_pred)]
            else:
                conf = draw(
                    st.lists(
                        st.sampled_from([-0.2, 0.1, 0.5, 0.9]), min_size=n_pred, max_size=n_pred
                    )
                )
            pred = [[x, y, c] for (x, y), c in zip(xy, conf)]
            frames.append(Frame(s, f, np.array(gt).reshape(-1, 2), np.array(pred).reshape(-1, 3)))
    return frames


@SETTINGS
@given(frame_sets(), st.sampled_from(["toolkit", "strict"]))
def test_vectorised_equals_the_literal_loop(frames: list[Frame], mode: str) -> None:
    fast = evaluate_lap(frames, thresholds=THRESHOLDS, mode=mode)
    slow = naive_lap(frames, THRESHOLDS, mode)
    for tau in THRESHOLDS:
        assert fast.ap_at(tau) == pytest.approx(slow[tau], abs=1e-9)
        assert 0.0 <= fast.ap_at(tau) <= 100.0


@SETTINGS
@given(
    frame_sets(distinct_conf=True), st.sampled_from(["toolkit", "strict"]), st.integers(0, 2**16)
)
def test_row_order_does_not_matter_with_distinct_confidences(
    frames: list[Frame], mode: str, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    shuffled = [
        Frame(f.sequence, f.frame, f.gt, f.pred[rng.permutation(len(f.pred))]) for f in frames
    ]
    reordered = [shuffled[k] for k in rng.permutation(len(shuffled))]
    a = evaluate_lap(frames, thresholds=THRESHOLDS, mode=mode)
    b = evaluate_lap(reordered, thresholds=THRESHOLDS, mode=mode)
    assert a.ap == pytest.approx(b.ap, abs=1e-12)


@SETTINGS
@given(
    st.integers(0, 2**16), st.sampled_from(["later", "earlier"]), st.sampled_from([0.0, 0.1, 1e9])
)
def test_rounds_match_a_sequential_loop_on_dense_frames(
    seed: int, gt_tie: str, switch: float
) -> None:
    # Dense frames (many competing detections per GT point) stress the round-based matching;
    # ``switch`` = 0 runs rounds to the end, 1e9 hands over to the in-order loop after one round.
    rng = np.random.default_rng(seed)
    monkeypatch = pytest.MonkeyPatch()
    monkeypatch.setattr(sequential_matching, "LOOP_SWITCH_RATIO", switch)
    n_frames = 3
    gt = rng.integers(0, 12, (30, 2)).astype(float)
    det = rng.integers(0, 12, (40, 2)).astype(float)
    gg, dg = rng.integers(0, n_frames, 30), np.sort(rng.integers(0, n_frames, 40))
    taus = np.array([0.0, 1.0, 1.5, 3.0, 8.0])
    try:
        fast = sequential_greedy_match(det, dg, gt, gg, taus, gt_tie=gt_tie)
    finally:
        monkeypatch.undo()
    for t, tau in enumerate(taus):
        taken = np.zeros(len(gt), bool)
        for d in range(len(det)):
            dist = np.sqrt(((gt - det[d]) ** 2).sum(1))
            ok = (gg == dg[d]) & ~taken & (dist <= tau)
            if ok.any():
                cand = np.flatnonzero(ok & (dist == dist[ok].min()))
                taken[cand[-1] if gt_tie == "later" else cand[0]] = True
                assert fast[t, d]
            else:
                assert not fast[t, d]


@SETTINGS
@given(
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)),
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)),
    st.sampled_from(["toolkit", "strict"]),
)
def test_garbage_arrays_give_data_error_or_a_valid_result(
    gt: np.ndarray, pred: np.ndarray, mode: str
) -> None:
    try:
        frame = Frame(0, 0, gt, pred)
    except DataError:
        return
    r = evaluate_lap([frame], mode=mode)
    assert all(0.0 <= v <= 100.0 for v in r.ap.values())
