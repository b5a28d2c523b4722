"""``python src/eval.py`` as a user runs it: files written, and bad input ending with exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dotloc.evaluation.prediction_files import read_prediction_file
from tests.eval_cli.conftest import run_eval_script, synthetic_overrides
from tests.eval_cli.helpers import with_confidence, write_dot_tree, write_predictions

METRIC_KEYS = {
    "mode",
    "lmap",
    "ap",
    "f1@5",
    "precision@5",
    "recall@5",
    "mae",
    "rmse",
    "nmae",
    "n_images",
    "n_gt",
    "n_pred",
}


def test_ckpt_run_writes_every_output(tiny_data: Path, tiny_ckpt: Path, tmp_path: Path):
    run_dir = tmp_path / "run"
    proc = run_eval_script(
        [f"ckpt={tiny_ckpt}", *synthetic_overrides(tiny_data), f"hydra.run.dir={run_dir}"]
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    labels = sorted((tiny_data / "synthetic" / "labels").rglob("*.txt"))
    test_seqs = (tiny_data / "synthetic" / "test.txt").read_text().split()
    stems = sorted(p.stem for p in labels if p.parent.name in test_seqs)
    written = sorted(p.name for p in (run_dir / "predictions").glob("*_loc.txt"))
    assert written == [f"{s}_loc.txt" for s in stems]
    for name in written:  # readable, in the frame (512 x 288), confidences above the threshold
        pred = read_prediction_file(run_dir / "predictions" / name)
        assert pred.shape[1] == 3
        assert np.all((pred[:, 0] < 512) & (pred[:, 1] < 288)) and np.all(pred[:, 2] > 0.05)

    doc = json.loads((run_dir / "metrics.json").read_text())
    assert METRIC_KEYS <= set(doc)
    assert doc["mode"] == "toolkit"
    assert list(doc["ap"]) == [str(t) for t in range(1, 26)]
    assert abs(doc["lmap"] - np.mean(list(doc["ap"].values()))) < 1e-9
    assert doc["n_images"] == len(stems)
    gt_total = sum(len(p.read_text().split("\n")) - 1 for p in labels if p.parent.name in test_seqs)
    assert doc["n_gt"] == gt_total
    assert doc["n_pred"] == sum(
        len(read_prediction_file(run_dir / "predictions" / n)) for n in written
    )
    assert doc["run"]["method"] == "dot" and doc["run"]["extraction"]["threshold"] == 0.05

    rows = (run_dir / "per_sequence.csv").read_text().splitlines()
    assert rows[0].split(",")[:4] == ["sequence", "n_frames", "n_gt", "n_pred"]
    assert [r.split(",")[0] for r in rows[1:]] == test_seqs
    assert (run_dir / "lap_curve.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "L-mAP" in proc.stdout and "F1@5" in proc.stdout


def test_missing_prediction_file_exits_2_naming_it(tmp_path: Path):
    gt = write_dot_tree(
        tmp_path / "tree", {"test": {"0001": [[(20, 20)], [(30, 30)]]}}, images=False
    )
    first, second = sorted(gt)
    write_predictions(tmp_path / "preds", {first: with_confidence(gt[first])})
    proc = run_eval_script(
        [
            f"preds={tmp_path / 'preds'}",
            "data=upcount",
            f"data.root={tmp_path / 'tree'}",
            f"hydra.run.dir={tmp_path / 'run'}",
        ]
    )
    assert proc.returncode == 2
    assert f"{second}_loc.txt" in proc.stderr and "missing='empty'" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "run" / "metrics.json").exists()
