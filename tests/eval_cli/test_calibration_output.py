"""src/eval.py's ``detection_calibration`` in metrics.json: recall and precision at 10 px with
intervals over sequences, AUROC and ECE of the confidences, against a hand-computed case."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dotloc.eval.eval_task import run_eval
from tests.eval_cli.conftest import compose_eval
from tests.eval_cli.helpers import write_dot_tree, write_predictions

SEQUENCES = {
    "0001": [[(20, 20), (40, 30), (52, 14)], [(16, 40), (33, 33)]],
    "0002": [[(25, 25)], [(44, 18), (14, 30), (50, 40)]],
}
# 0001: three found and a false point (0.25) far from all; one found, one missed
# 0002: one found 8 px away (within 10 px); three missed
# -> TP 5, FP 1, FN 4; per sequence (4, 1, 1) and (1, 0, 3)
PREDICTIONS = [
    [[20, 20, 0.95], [40, 30, 0.95], [52, 14, 0.95], [5, 45, 0.25]],
    [[16, 40, 0.95]],
    [[33, 25, 0.95]],
    np.zeros((0, 3)),
]


def evaluate(tmp_path, n_boot: int) -> dict:
    root = tmp_path / "tree"
    gt = write_dot_tree(root, {"test": SEQUENCES}, images=False)
    preds = dict(zip(sorted(gt), (np.asarray(p, float) for p in PREDICTIONS), strict=True))
    pred_dir = write_predictions(tmp_path / "preds", preds)
    out = tmp_path / "run"
    overrides = [
        f"preds={pred_dir}", "data=upcount", f"data.root={root}", "data.frame_size=[64,48]",
        f"bootstrap.n_boot={n_boot}",
    ]  # fmt: skip
    run_eval(compose_eval(overrides, out))
    return json.loads((out / "metrics.json").read_text())


def test_metrics_json_holds_the_detection_calibration_at_10_px(tmp_path) -> None:
    doc = evaluate(tmp_path, n_boot=200)
    cal = doc["detection_calibration"]
    assert cal["radius"] == 10.0 and cal["n_frames"] == 4
    assert (cal["tp"], cal["fp"], cal["fn"]) == (5, 1, 4)
    assert cal["recall"] == pytest.approx(5 / 9) and cal["precision"] == pytest.approx(5 / 6)
    assert cal["points_per_frame"] == pytest.approx(6 / 4)
    assert cal["people_per_frame"] == pytest.approx(9 / 4)
    assert cal["auroc"] == pytest.approx(1.0)
    # five at 0.95 all true (|1 - 0.95| * 5/6), one at 0.25 false (|0 - 0.25| * 1/6)
    assert cal["ece"] == pytest.approx(1 / 12)
    assert cal["reliability"][9]["count"] == 5 and cal["reliability"][2]["fraction_true"] == 0.0
    # the two sequences resampled: recall 4/5 (0001 twice) .. 1/4 (0002 twice), precision
    # 8/10 .. 1 (0002 has no false point)
    assert cal["recall_ci95"]["ci"] == pytest.approx([1 / 4, 4 / 5])
    assert cal["precision_ci95"]["ci"] == pytest.approx([0.8, 1.0])
    assert cal["recall_ci95"]["unit"] == "sequence" and cal["recall_ci95"]["n_units"] == 2
    assert doc["precision@5"] == pytest.approx(4 / 6)  # at 5 px the 8 px point is false


def test_no_intervals_with_n_boot_zero(tmp_path) -> None:
    cal = evaluate(tmp_path, n_boot=0)["detection_calibration"]
    assert cal["recall"] == pytest.approx(5 / 9)
    assert "recall_ci95" not in cal and "precision_ci95" not in cal


def test_console_summary_shows_recall_precision_and_auroc(tmp_path) -> None:
    from dotloc.eval.outputs import summary_rows

    root = tmp_path / "tree"
    gt = write_dot_tree(root, {"test": SEQUENCES}, images=False)
    preds = dict(zip(sorted(gt), (np.asarray(p, float) for p in PREDICTIONS), strict=True))
    pred_dir = write_predictions(tmp_path / "preds", preds)
    overrides = [
        f"preds={pred_dir}", "data=upcount", f"data.root={root}", "data.frame_size=[64,48]",
        "bootstrap.n_boot=0",
    ]  # fmt: skip
    result = run_eval(compose_eval(overrides, tmp_path / "run"))
    rows = dict(summary_rows(result))
    assert rows["detection at 10 px: recall / precision"] == (
        "0.556 / 0.833 (confidence AUROC true vs false 1.00)"
    )
