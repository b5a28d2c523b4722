"""The metric registry: one document from both front ends, hand-computed; a new metric is one
function and one registration and shows up everywhere."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.eval.outputs import summary_rows, write_outputs
from dotloc.evaluation import Frame, LocalizationMetrics, evaluate_lap
from dotloc.evaluation.metrics_file import metrics_document, write_json
from dotloc.evaluation.results import score_frames
from dotloc.evaluation.scores import (
    Metric,
    Scores,
    metric,
    register,
    registered,
    reported_keys,
    score,
    summary_keys,
    unregister,
)
from dotloc.reporting.runs import Run, ablation_table
from dotloc.training.records import record_summary

DOC_KEYS = [
    "mode", "lmap", "ap", "f1@5", "precision@5", "recall@5", "mae", "rmse", "nmae",
    "n_images", "n_gt", "n_pred",
]


def frames() -> list[Frame]:
    """One sequence of three frames, five people, three detections ranked 0.9, 0.8, 0.7:

    - frame 0: both people; one found exactly (0.9), one false detection far away (0.8);
    - frame 1: one person, detected 6.7 px off (0.7): a hit at τ >= 7 px, a miss below;
    - frame 2: two people, no detection.

    τ >= 7: hit, miss, hit over 5 people: AP = 1/5 * 1 + 1/5 * 2/3 = 33.33 %;
    τ <= 6: hit, miss, miss: AP = 1/5 = 20 %; L-mAP over 1..25 = (6 * 20 + 19 * 33.33) / 25.
    F1 at 5 px: TP 1, FP 2, FN 4. Counts 2/2, 1/1, 0/2: MAE 2/3, RMSE sqrt(4/3), nMAE 2/9.
    """
    return [
        Frame(0, 0, np.array([[100.0, 100.0], [200.0, 100.0]]),
              np.array([[100.0, 100.0, 0.9], [300.0, 300.0, 0.8]])),
        Frame(0, 1, np.array([[100.0, 100.0]]), np.array([[106.0, 103.0, 0.7]])),
        Frame(0, 2, np.array([[50.0, 50.0], [60.0, 200.0]]), np.zeros((0, 3))),
    ]


LMAP = (6 * 20.0 + 19 * 100 / 3) / 25


def by_hand() -> dict:
    return {
        "mode": "toolkit",
        "lmap": LMAP,
        "ap": {str(t): (20.0 if t <= 6 else 100 / 3) for t in range(1, 26)},
        "f1@5": 0.25,
        "precision@5": 1 / 3,
        "recall@5": 0.2,
        "mae": 2 / 3,
        "rmse": math.sqrt(4 / 3),
        "nmae": 2 / 9,
        "n_images": 3,
        "n_gt": 5,
        "n_pred": 3,
    }


def metric_of(fs: list[Frame], **kwargs) -> LocalizationMetrics:
    m = LocalizationMetrics(**kwargs)
    m.update(
        [torch.from_numpy(f.pred) for f in fs],
        [torch.from_numpy(f.gt) for f in fs],
        torch.tensor([f.sequence for f in fs]),
        torch.tensor([f.frame for f in fs]),
        torch.arange(len(fs)),
    )
    return m


def test_scores_match_the_hand_computed_values() -> None:
    values = score(frames()).values()
    expected = by_hand()
    assert values["lmap"] == pytest.approx(LMAP)
    assert [values[f"ap@{t}"] for t in (5, 10, 15, 20)] == pytest.approx([20.0, *[100 / 3] * 3])
    for key in ("f1@5", "precision@5", "recall@5", "mae", "rmse", "nmae"):
        assert values[key] == pytest.approx(expected[key]), key
    assert (values["n_images"], values["n_gt"], values["n_pred"]) == (3.0, 5.0, 3.0)
    assert all(type(v) is float for k, v in values.items() if k != "ap")
    assert values["ap"] == pytest.approx(evaluate_lap(frames()).ap)


def test_both_front_ends_write_the_same_document() -> None:
    from_metric = metrics_document(metric_of(frames()).compute(), "toolkit")
    result = score_frames(frames())
    from_eval = {k: v for k, v in result.metrics().items() if k not in ("evaluated", "relative", "run")}
    assert from_metric == from_eval  # equal, no tolerance
    assert list(from_metric) == DOC_KEYS
    expected = by_hand()
    assert {k: v for k, v in from_metric.items() if k != "ap"} == pytest.approx(
        {k: v for k, v in expected.items() if k != "ap"}
    )
    assert from_metric["ap"] == pytest.approx(expected["ap"])
    assert isinstance(from_metric["n_gt"], int) and isinstance(from_metric["mae"], float)


def test_reported_thresholds_are_scored_outside_the_chosen_ones() -> None:
    s = score(frames(), thresholds=[7, 8])
    assert s.thresholds == (7, 8) and s.lmap == pytest.approx(100 / 3)
    values = s.values()
    assert list(values["ap"]) == [7, 8] and values["ap@5"] == pytest.approx(20.0)
    doc = metrics_document(values, s.mode)
    assert doc["ap"] == pytest.approx({"7": 100 / 3, "8": 100 / 3}) and "ap@5" not in doc
    assert record_summary(values)["ap@5"] == pytest.approx(20.0)
    with pytest.raises(ConfigError, match="numbers"):
        score(frames(), thresholds=["five"])


def test_f1_keys_follow_the_radius() -> None:
    values = metric_of(frames(), f1_radius=7.0).compute()
    assert {"f1@7", "precision@7", "recall@7"} <= set(values) and "f1@5" not in values
    assert values["f1@7"] == pytest.approx(2 * 2 / (2 * 2 + 1 + 3))  # TP 2, FP 1, FN 3
    doc = metrics_document(values, "toolkit", f1_radius=7.0)
    assert doc["recall@7"] == pytest.approx(0.4)


def test_the_console_table_shows_every_metric() -> None:
    rows = dict(summary_rows(score_frames(frames())))
    assert list(rows)[:7] == [
        "L-mAP (%, τ 1..25 px)", "L-AP@5 (%)", "L-AP@10 (%)", "L-AP@15 (%)", "L-AP@20 (%)",
        "F1@5 (0-1)", "precision@5 (0-1)",
    ]
    # the console shows what metrics.json holds: L-AP in percent, F1 as a fraction
    assert rows["L-mAP (%, τ 1..25 px)"] == f"{LMAP:.2f}" and rows["F1@5 (0-1)"] == "0.250"
    assert (rows["nMAE (per image, /(gt+1))"], rows["images"], rows["GT points"]) == ("0.2222", "3", "5")


def test_the_registry_keys() -> None:
    assert [m.name() for m in registered()] == [
        "lmap", "ap@5", "ap@10", "ap@15", "ap@20", "f1@5", "precision@5", "recall@5",
        "mae", "rmse", "nmae", "n_images", "n_gt", "n_pred",
    ]
    assert summary_keys() == ("lmap", "ap@5", "ap@10", "ap@15", "ap@20", "f1@5", "mae")
    assert reported_keys() == ("lmap", "ap@5", "ap@10", "f1@5", "mae")
    with pytest.raises(ConfigError, match="already registered"):
        register(Metric("mae", lambda s: 0.0, "MAE again"))
    with pytest.raises(ConfigError, match="reserved"):
        register(Metric("ap", lambda s: 0.0, "AP"))


@pytest.fixture
def missed():
    """A new metric, one function and one registration: the people missed at the F1 radius."""

    @metric("missed@{radius}", label="missed@{radius}", kind=int, reported=True)
    def _missed(s: Scores) -> float:
        return s.f1.fn

    yield "missed@5"
    unregister("missed@{radius}")


def test_a_new_metric_appears_everywhere(missed: str, tmp_path: Path) -> None:
    values = metric_of(frames()).compute()
    assert values[missed] == 4.0
    doc = metrics_document(values, "toolkit")
    assert list(doc)[-1] == missed and doc[missed] == 4 and isinstance(doc[missed], int)
    assert record_summary(values)[missed] == 4
    assert missed in summary_keys() and missed in reported_keys()

    result = score_frames(frames())
    assert dict(summary_rows(result))[missed] == "4"
    paths = write_outputs(result, tmp_path / "eval", predictions=False)
    assert json.loads(paths["metrics"].read_text())[missed] == 4

    run_dir = tmp_path / "run"
    write_json(run_dir / "metrics.json", doc)
    run = Run(run_dir, {"encoder": "resnet18", "loss": "pdl", "pd": True, "data": "synthetic"}, doc)
    header, rows = ablation_table([run])
    assert header[-1] == f"synthetic {missed}" and rows[0][-1] == 4.0
    assert Run(run_dir, {"test": {missed: 3}}).get(missed) == 3  # from the record's summary


def test_unregistered_metric_is_gone() -> None:
    assert "missed@5" not in score(frames()).values()
