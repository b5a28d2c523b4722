"""L-AP by sequence, altitude band and crowd size (dotloc.reporting.breakdown), hand-computed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dotloc.errors import ConfigError
from dotloc.evaluation import Frame, evaluate_lap
from dotloc.reporting.breakdown import (
    Bands,
    breakdown_table,
    frame_altitude,
    lap_by_group,
)


def frames() -> list[Frame]:
    """A: 3 people found exactly (30 m); B: 2 people, one found, one false positive ranked
    first (70 m); C: nobody, two detections (30 m). Points stay > 25 px from each other and
    from the borders, so every threshold 1..25 px gives the same matches."""
    a_gt = np.array([[100.0, 100.0], [200.0, 100.0], [300.0, 100.0]])
    a_pred = np.column_stack([a_gt, [0.7, 0.6, 0.5]])
    b_gt = np.array([[100.0, 200.0], [300.0, 200.0]])
    b_pred = np.array([[400.0, 250.0, 0.9], [100.0, 200.0, 0.8]])
    c_pred = np.array([[150.0, 150.0, 0.95], [250.0, 150.0, 0.4]])
    return [
        Frame("A", 1, a_gt, a_pred, (512, 288), "A__0001__30.0"),
        Frame("B", 1, b_gt, b_pred, (512, 288), "B__0001__70.0"),
        Frame("C", 1, np.zeros((0, 2)), c_pred, (512, 288), "C__0001__30.0"),
    ]


def test_real_bands_are_half_open_with_readable_labels() -> None:
    bands = Bands((40, 60, 80), unit=" m")
    assert bands.labels == ["< 40 m", "40-60 m", "60-80 m", ">= 80 m"]
    assert [bands.label(v) for v in (39.9, 40, 59.99, 60, 80, 101)] == [
        "< 40 m", "40-60 m", "40-60 m", "60-80 m", ">= 80 m", ">= 80 m",
    ]
    assert bands.label(math.nan) == "unknown"


def test_integer_bands_name_their_members() -> None:
    bands = Bands((1, 20, 50, 100), integer=True)
    assert bands.labels == ["0", "1-19", "20-49", "50-99", "100+"]
    assert [bands.label(n) for n in (0, 1, 19, 20, 99, 100, 5000)] == [
        "0", "1-19", "1-19", "20-49", "50-99", "100+", "100+",
    ]
    assert Bands((2, 3), integer=True).labels == ["0-1", "2", "3+"]


@pytest.mark.parametrize(
    ("edges", "integer", "message"),
    [((60, 40), False, "increasing"), ((), False, "increasing"), ((0, 10), True, "whole numbers"),
     ((2.5,), True, "whole numbers")],
)
def test_bad_band_edges_are_refused(edges, integer, message) -> None:
    with pytest.raises(ConfigError, match=message):
        Bands(edges, integer=integer)


def test_altitude_comes_from_upcount_style_names_only() -> None:
    def named(name):
        return Frame("s", 1, np.zeros((0, 2)), np.zeros((0, 3)), name=name)

    assert frame_altitude(named("0007__0012__61.5")) == 61.5
    for name in ("img001001", None, "0007__0012__high", "a__b"):
        assert math.isnan(frame_altitude(named(name)))


def test_by_sequence_matches_evaluate_lap_per_sequence() -> None:
    groups = lap_by_group(frames(), "sequence")
    assert [g.group for g in groups] == ["A", "B", "C"]
    a, b, c = groups
    assert a.lmap == pytest.approx(100.0) and a.n_gt == 3 and a.n_pred == 3
    # ranked FP, TP over 2 GT: precision 0, 1/2 at recall 0, 1/2 -> AP = 1/2 * 1/2 = 25 %
    assert b.lmap == pytest.approx(25.0) and b.ap[10.0] == pytest.approx(25.0)
    assert c.lmap is None and c.ap == {} and c.n_evaluated == 0 and c.n_pred == 2
    whole = evaluate_lap(frames(), per_sequence=True)
    for g in (a, b):
        assert g.lmap == pytest.approx(whole.sequences[g.group].lmap)


def test_by_altitude_pools_the_frames_of_each_band() -> None:
    groups = lap_by_group(frames(), "altitude")
    assert [(g.group, g.n_frames, g.n_gt) for g in groups] == [("< 40 m", 2, 3), ("60-80 m", 1, 2)]
    # toolkit mode: C's frame has no GT, so its detections are not scored and A's 100 % stays
    assert groups[0].lmap == pytest.approx(100.0) and groups[0].n_evaluated == 1
    assert groups[1].lmap == pytest.approx(25.0)
    # strict mode scores C's two detections: ranked FP(0.95) TP TP TP FP(0.4) over 3 GT
    strict = lap_by_group(frames(), "altitude", mode="strict")
    assert strict[0].n_evaluated == 2
    # precision 0, 1/2, 2/3, 3/4, 3/5 at recall 0, 1/3, 2/3, 1, 1: interpolated 3/4 throughout
    assert strict[0].lmap == pytest.approx(75.0)


def test_by_count_bands_frames_by_their_number_of_people() -> None:
    groups = lap_by_group(frames(), "count")
    assert [g.group for g in groups] == ["0", "1-19"]
    assert groups[0].lmap is None
    # A and B pooled: FP(0.9) TP(0.8) TP TP TP over 5 GT -> precision 4/5 up to recall 4/5
    assert groups[1].lmap == pytest.approx(64.0)
    narrow = lap_by_group(frames(), "count", count_edges=[3])
    assert [(g.group, g.n_frames) for g in narrow] == [("0-2", 2), ("3+", 1)]


def test_drone_crowd_names_fall_in_the_unknown_altitude_band() -> None:
    renamed = [Frame(f.sequence, f.frame, f.gt, f.pred, f.image_size, f"img00{i}001")
               for i, f in enumerate(frames(), start=1)]
    groups = lap_by_group(renamed, "altitude")
    assert [(g.group, g.n_frames) for g in groups] == [("unknown", 3)]


def test_thresholds_decide_lmap_and_report_columns_are_always_there() -> None:
    fs = frames()
    fs[0] = Frame("A", 1, fs[0].gt, fs[0].pred + [[3.0, 0.0, 0.0]], (512, 288), fs[0].name)
    (a,) = [g for g in lap_by_group(fs, "sequence", thresholds=[1, 2, 3, 4]) if g.group == "A"]
    # A's predictions are 3 px off: found from 3 px on, so AP 0, 0, 100, 100 -> L-mAP 50
    assert a.lmap == pytest.approx(50.0)
    assert a.ap[10.0] == pytest.approx(100.0) and set(a.ap) == {1.0, 2.0, 3.0, 4.0, 10.0, 15.0, 20.0}


def test_a_function_can_group_and_unknown_names_are_refused() -> None:
    groups = lap_by_group(frames(), lambda f: "crowded" if len(f.gt) > 2 else "sparse")
    assert [(g.group, g.n_frames) for g in groups] == [("crowded", 1), ("sparse", 2)]
    with pytest.raises(ConfigError, match="sequence"):
        lap_by_group(frames(), "weather")


def test_breakdown_table_rows_hold_numbers_and_none_for_unscored_groups() -> None:
    header, rows = breakdown_table(lap_by_group(frames(), "count"), "people")
    assert header == ["people", "frames", "GT", "pred", "L-mAP", "L-AP@10", "L-AP@15", "L-AP@20"]
    assert rows[0] == ["0", 1, 0, 2, None, None, None, None]
    assert rows[1][:4] == ["1-19", 2, 5, 5] and rows[1][4] == pytest.approx(64.0)
