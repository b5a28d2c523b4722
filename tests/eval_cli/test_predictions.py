"""Scoring prediction files (``preds=DIR``): AP against hand-computed cases, missing files,
toolkit against strict mode, the per-sequence table, DroneCrowd's layout."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from dotloc.errors import DataError
from dotloc.eval.eval_task import run_eval
from dotloc.eval.evaluate import evaluate_predictions
from dotloc.eval.options import ScoringOptions
from dotloc.evaluation.frames_file import read_frames
from dotloc.evaluation.lap import evaluate_lap
from tests.eval_cli.conftest import compose_eval
from tests.eval_cli.helpers import with_confidence, write_dot_tree, write_predictions

# points at least 10 px from the left / top border (the toolkit moves nearer ones to 10 px)
SEQUENCES = {
    "0001": [[(20, 20), (40, 30), (52, 14)], [(16, 40), (33, 33)]],
    "0002": [[(25, 25)], [(44, 18), (14, 30), (50, 40)]],
}
DATA = {"dataset": "upcount", "frame_size": [64, 48]}


@pytest.fixture
def labels(tmp_path: Path) -> tuple[Path, dict[str, np.ndarray]]:
    root = tmp_path / "tree"
    return root, write_dot_tree(root, {"test": SEQUENCES}, images=False)


def score(tmp_path: Path, root: Path, preds: dict, mode: str = "toolkit", **options):
    pred_dir = write_predictions(tmp_path / "preds", preds)
    data = {**DATA, "root": str(root)}
    return evaluate_predictions(pred_dir, data, "test", scoring=ScoringOptions(mode), **options)


def test_perfect_predictions_score_100_everywhere(tmp_path, labels):
    root, gt = labels
    result = score(tmp_path, root, {s: with_confidence(p) for s, p in gt.items()})
    assert result.ap == {t: pytest.approx(100.0) for t in range(1, 26)}
    assert result.lmap == pytest.approx(100.0)
    assert (result.f1.f1, result.counts.mae, result.counts.rmse) == (1.0, 0.0, 0.0)
    assert len(result.frames) == 4 and result.lap.n_gt_total == 9


def test_predictions_shifted_by_3_px(tmp_path, labels):
    root, gt = labels
    result = score(tmp_path, root, {s: with_confidence(p, (3.0, 0.0)) for s, p in gt.items()})
    assert result.ap[1] == 0.0 and result.ap[2] == 0.0
    assert all(result.ap[t] == pytest.approx(100.0) for t in range(3, 26))
    assert result.lmap == pytest.approx(100.0 * 23 / 25)
    assert result.f1.f1 == 1.0  # 3 px is within the F1 radius of 5 px


def test_missing_file_is_an_error_naming_it(tmp_path, labels):
    root, gt = labels
    missing = sorted(gt)[1]
    with pytest.raises(DataError, match=f"{missing}_loc.txt"):
        score(tmp_path, root, {s: with_confidence(p) for s, p in gt.items() if s != missing})


def test_missing_file_as_empty_warns_and_scores(tmp_path, labels):
    root, gt = labels
    missing = "0001__0001__50.0"  # 2 of the 9 GT points
    preds = {s: with_confidence(p) for s, p in gt.items() if s != missing}
    with pytest.warns(UserWarning, match="counted as empty"):
        result = score(tmp_path, root, preds, missing="empty")
    # all 7 detections are TPs, ranked first: precision 1 up to recall 7/9
    assert result.lmap == pytest.approx(100.0 * 7 / 9)
    assert result.info["n_missing"] == 1 and result.info["missing_stems"] == [missing]
    assert result.counts.mae == pytest.approx(2 / 4)
    with pytest.warns(UserWarning, match="skipped with their GT"):
        skipped = score(tmp_path, root, preds, missing="skip")
    assert skipped.lmap == pytest.approx(100.0) and len(skipped.frames) == 3


def test_strict_mode_counts_detections_on_empty_frames(tmp_path):
    root = tmp_path / "tree"
    gt = write_dot_tree(root, {"test": {"0001": [[(20, 20), (40, 30)], []]}}, images=False)
    full, empty = sorted(gt)
    preds = {full: np.array([[20, 20, 0.9], [40, 30, 0.8]]), empty: np.array([[30, 30, 0.95]])}
    toolkit = score(tmp_path, root, preds, mode="toolkit")
    strict = score(tmp_path, root, preds, mode="strict")
    assert toolkit.lmap == pytest.approx(100.0)  # the toolkit never looks at the empty frame
    # strict: FP (0.95), TP, TP -> interpolated precision 2/3 over the whole recall range
    assert strict.lmap == pytest.approx(200.0 / 3)
    assert toolkit.lap.n_pred == 2 and strict.lap.n_pred == 3


def test_script_writes_metrics_and_sequence_table(tmp_path, labels):
    root, gt = labels
    # sequence 0002 without any detection: the toolkit skips it with its GT
    preds = {
        s: with_confidence(p) if s.startswith("0001") else np.zeros((0, 3)) for s, p in gt.items()
    }
    pred_dir = write_predictions(tmp_path / "preds", preds)
    out = tmp_path / "run"
    cfg = compose_eval(
        [
            f"preds={pred_dir}",
            "data=upcount",
            f"data.root={root}",
            "data.frame_size=[64,48]",
            "relative=true",
        ],
        out,
    )
    result = run_eval(cfg)
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["lmap"] == pytest.approx(100.0) == result.lmap
    assert doc["evaluated"]["skipped_sequences"] == ["0002"]
    assert doc["n_gt"] == 9 and doc["evaluated"]["n_gt"] == 5
    assert doc["mae"] == pytest.approx(4 / 4) and doc["n_images"] == 4
    assert doc["relative"]["lmap"] == pytest.approx(100.0) and "0.5%" in doc["relative"]["ap"]
    assert not (out / "predictions").exists()  # preds= does not copy the files it scores
    with (out / "per_sequence.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [r["sequence"] for r in rows] == ["0001", "0002"]
    assert rows[0]["evaluated"] == "True" and float(rows[0]["lmap"]) == pytest.approx(100.0)
    assert float(rows[0]["ap@10"]) == pytest.approx(100.0) and rows[0]["f1@5"] == "1"
    assert rows[1]["evaluated"] == "False" and rows[1]["lmap"] == "" and rows[1]["n_gt"] == "4"
    assert float(rows[1]["mae"]) == pytest.approx(2.0) and rows[1]["f1@5"] == "0"
    assert (out / "lap_curve.png").stat().st_size > 1000
    # the bootstrap interval: 2 sequences are too few, so frames are resampled
    low, high = doc["lmap_ci95"]
    assert low <= doc["lmap"] <= high == pytest.approx(100.0)
    assert doc["lmap_ci95_bootstrap"]["unit"] == "frame" and doc["lmap_ci95_bootstrap"]["n_units"] == 4
    # frames.npz scores to the same numbers without the data set
    back = read_frames(out / "frames.npz")
    assert evaluate_lap(back).lmap == pytest.approx(result.lmap) and len(back) == 4


def test_gt_outside_the_frame_is_scored_as_labelled(tmp_path):
    root = tmp_path / "tree"
    gt = write_dot_tree(root, {"test": {"0001": [[(20, 20), (64.5, 30)]]}}, images=False)
    preds = {s: with_confidence(p) for s, p in gt.items()}
    result = score(tmp_path, root, preds)
    assert result.lmap == pytest.approx(100.0)
    assert result.info["n_gt_outside_frame"] == 1


def test_dronecrowd_layout_needs_only_the_mat_files(tmp_path):
    root = tmp_path / "dronecrowd"
    gt_dir = root / "test_data" / "ground_truth"
    gt_dir.mkdir(parents=True)
    points = {
        "img001001": np.array([[100.5, 200.0], [900.0, 1000.25]]),
        "img001002": np.zeros((0, 2)),
        "img002001": np.array([[1500.0, 50.0]]),
    }
    for name, pts in points.items():
        scipy.io.savemat(str(gt_dir / f"GT_{name}.mat"), {"image_info": pts})
    preds = {
        "img001001": np.array([[100.5, 200.0, 0.9], [900.0, 1012.25, 0.8]]),  # 2nd: 12 px off
        "img001002": np.zeros((0, 3)),
        "img002001": np.array([[1500.0, 50.0, 0.7]]),
    }
    pred_dir = write_predictions(tmp_path / "preds", preds)
    result = evaluate_predictions(pred_dir, {"dataset": "dronecrowd", "root": str(root)}, "test")
    assert {(f.sequence, f.frame) for f in result.frames} == {("001", 1), ("001", 2), ("002", 1)}
    # below tau = 12 the ranking is TP, FP, TP: precision 1, 1/2, 2/3 at recall 1/3, 1/3, 2/3
    below = 100 * (1 / 3 + (2 / 3) * (1 / 3))
    assert result.ap[11] == pytest.approx(below) and result.ap[12] == pytest.approx(100.0)


def test_missing_dataset_root_is_a_clear_error(tmp_path):
    (tmp_path / "preds").mkdir()
    with pytest.raises(DataError, match="UP-COUNT not found"):
        evaluate_predictions(
            tmp_path / "preds", {"dataset": "upcount", "root": str(tmp_path / "nope")}
        )
