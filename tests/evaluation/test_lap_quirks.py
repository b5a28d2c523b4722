"""Each quirk of the toolkit protocol, in toolkit mode and fixed in strict mode."""

from __future__ import annotations

import pytest

from dotloc.evaluation import Frame, evaluate_lap


def ap(frames: list[Frame], tau: float, mode: str) -> float:
    return evaluate_lap(frames, thresholds=(tau,), mode=mode).ap_at(tau)


@pytest.mark.parametrize("point", [(4.0, 50.0), (50.0, 4.0), (-3.0, 50.0)])
def test_left_and_top_border_clamp(point: tuple[float, float]) -> None:
    # A detection 4 px from the left / top border becomes the box (4 - 10, ...) clamped to 0,
    # whose centre is 10 px: 6 px from the GT point it sits on (13 px for x = -3).
    frames = [Frame(0, 0, [point], [[*point, 0.9]])]
    shift = 10 - min(point)
    assert ap(frames, shift - 0.5, "toolkit") == 0.0
    assert ap(frames, shift, "toolkit") == pytest.approx(100.0)
    assert ap(frames, 1, "strict") == pytest.approx(100.0)


def test_right_and_bottom_borders_are_not_clamped() -> None:
    frames = [Frame(0, 0, [[3838.0, 2158.0]], [[3838.0, 2158.0, 0.9]])]
    assert ap(frames, 1, "toolkit") == pytest.approx(100.0)


def test_frames_without_gt_are_ignored_in_toolkit_mode() -> None:
    # Frame 1 has no people and one confident detection. Toolkit: never counted -> AP 100.
    # Strict: it is a false positive ranked first: precision 0, then 1/2 at recall 1 -> AP 50.
    frames = [
        Frame(0, 0, [[100.0, 100.0]], [[100.0, 100.0, 0.5]]),
        Frame(0, 1, [], [[300.0, 300.0, 0.99]]),
    ]
    tk = evaluate_lap(frames, thresholds=(5,))
    assert tk.ap[5] == pytest.approx(100.0) and (tk.n_frames, tk.n_pred) == (1, 1)
    st = evaluate_lap(frames, thresholds=(5,), mode="strict")
    assert st.ap[5] == pytest.approx(50.0) and (st.n_frames, st.n_pred) == (2, 2)


def test_sequence_without_detections_is_skipped_in_toolkit_mode() -> None:
    # Sequence 1 has a GT point and no detections. Toolkit: skipped, AP 100 over sequence 0.
    # Strict: its GT counts; recall reaches 1/2 at precision 1 -> AP 50.
    frames = [
        Frame(0, 0, [[100.0, 100.0]], [[100.0, 100.0, 0.5]]),
        Frame(1, 0, [[100.0, 100.0]], []),
    ]
    tk = evaluate_lap(frames, thresholds=(5,))
    assert tk.ap[5] == pytest.approx(100.0)
    assert tk.skipped_sequences == (1,) and tk.n_gt == 1 and not tk.sequences[1].evaluated
    st = evaluate_lap(frames, thresholds=(5,), mode="strict")
    assert st.ap[5] == pytest.approx(50.0) and st.skipped_sequences == () and st.n_gt == 2


def test_sequence_skip_looks_at_frames_between_its_first_and_last_gt_frame() -> None:
    # Sequence 1: GT on frames 2 and 4. A detection on empty frame 3 (inside the range) keeps
    # the sequence (its 2 GT points count as misses); one on frame 5 (outside) does not.
    base = Frame(0, 0, [[100.0, 100.0]], [[100.0, 100.0, 0.9]])
    seq1 = [Frame(1, 2, [[50.0, 50.0]], []), Frame(1, 4, [[60.0, 60.0]], [])]
    inside = evaluate_lap([base, *seq1, Frame(1, 3, [], [[10.0, 10.0, 0.1]])], thresholds=(5,))
    assert inside.n_gt == 3 and inside.ap[5] == pytest.approx(100 / 3)
    outside = evaluate_lap([base, *seq1, Frame(1, 5, [], [[10.0, 10.0, 0.1]])], thresholds=(5,))
    assert outside.n_gt == 1 and outside.skipped_sequences == (1,)


def test_equally_near_gt_points_go_to_the_later_one_in_toolkit_mode() -> None:
    # g1 (100, 100), g2 (110, 100); p1 (105, 100, .9) is 5 px from both; p2 (101, 100, .8) is
    # 1 px from g1 and 9 px from g2; tau = 5.
    # Toolkit: p1 takes the later g2, p2 takes g1 -> 2 TP -> AP 100.
    # Strict: p1 takes the earlier g1, p2 has nothing within 5 px -> precision 1, 1/2 at
    #   recall 1/2 -> AP 50.
    frames = [
        Frame(0, 0, [[100.0, 100.0], [110.0, 100.0]], [[105.0, 100.0, 0.9], [101.0, 100.0, 0.8]])
    ]
    assert ap(frames, 5, "toolkit") == pytest.approx(100.0)
    assert ap(frames, 5, "strict") == pytest.approx(50.0)


def test_equal_confidences_within_a_frame() -> None:
    # g1 (100, 100), g2 (95, 100); p1 (98, 100) is 2 px from g1, 3 px from g2; p2 (101, 100) is
    # 1 px from g1, 6 px from g2; both confidence .5, tau = 3.5.
    # Toolkit (later row first): p2 takes g1, p1 takes g2 -> 2 TP -> AP 100.
    # Strict (file order): p1 takes g1, p2 finds nothing -> 1 TP, 1 FP at one operating point
    #   (precision 1/2, recall 1/2) -> AP 25.
    gt = [[100.0, 100.0], [95.0, 100.0]]
    p1, p2 = [98.0, 100.0, 0.5], [101.0, 100.0, 0.5]
    assert ap([Frame(0, 0, gt, [p1, p2])], 3.5, "toolkit") == pytest.approx(100.0)
    assert ap([Frame(0, 0, gt, [p1, p2])], 3.5, "strict") == pytest.approx(25.0)
    # Reversed rows reverse the roles: toolkit p1 takes g1, p2 finds nothing; pooled in that
    # order (TP, FP; the toolkit does not group ties) -> precision 1 at recall 1/2 -> AP 50.
    assert ap([Frame(0, 0, gt, [p2, p1])], 3.5, "toolkit") == pytest.approx(50.0)
    assert ap([Frame(0, 0, gt, [p2, p1])], 3.5, "strict") == pytest.approx(100.0)


def test_equal_confidences_across_frames() -> None:
    # A TP on frame 0 and an FP on frame 1, both confidence .5; 2 GT points.
    # Toolkit keeps pooled order (frame 0 first): TP, FP -> precision 1 at recall 1/2 -> AP 50;
    #   with the frame ids swapped: FP, TP -> precision 1/2 at recall 1/2 -> AP 25.
    # Strict: the tie is one operating point (precision 1/2, recall 1/2) -> AP 25 either way.
    def frames(tp_frame: int, fp_frame: int) -> list[Frame]:
        return [
            Frame(0, tp_frame, [[100.0, 100.0]], [[100.0, 100.0, 0.5]]),
            Frame(0, fp_frame, [[100.0, 100.0]], [[300.0, 300.0, 0.5]]),
        ]

    assert ap(frames(0, 1), 5, "toolkit") == pytest.approx(50.0)
    assert ap(frames(1, 0), 5, "toolkit") == pytest.approx(25.0)
    assert ap(frames(0, 1), 5, "strict") == pytest.approx(25.0)
    assert ap(frames(1, 0), 5, "strict") == pytest.approx(25.0)


def test_negative_confidences_are_clamped_to_zero_in_toolkit_mode() -> None:
    # Row 0 an FP at confidence -0.1, row 1 a TP at -0.5. Toolkit clamps both to 0 (a tie; the
    # later row, the TP, comes first) -> AP 100. Strict ranks the FP first -> AP 50.
    frames = [Frame(0, 0, [[100.0, 100.0]], [[300.0, 300.0, -0.1], [100.0, 100.0, -0.5]])]
    assert ap(frames, 5, "toolkit") == pytest.approx(100.0)
    assert ap(frames, 5, "strict") == pytest.approx(50.0)


def test_string_ids_sort_like_the_toolkit() -> None:
    # UP-COUNT style ids: sequences "0007" < "0012"; frames sorted numerically.
    frames = [
        Frame("0012", 3, [[100.0, 100.0]], [[100.0, 100.0, 0.5]]),
        Frame("0007", 10, [[100.0, 100.0]], [[300.0, 300.0, 0.5]]),
    ]
    # pooled order: "0007" (FP) before "0012" (TP) -> AP 25 (see the test above)
    assert ap(frames, 5, "toolkit") == pytest.approx(25.0)
