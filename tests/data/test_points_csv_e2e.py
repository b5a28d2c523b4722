"""A folder of images + points.csv, made from tiny synthetic frames, trains, evaluates and
predicts through the scripts, as docs/datasets.md tells a user to run them."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from dotloc.data.labels import read_points
from tests.conftest import make_tiny_data, run_script, tiny_overrides

SIZE = ["data.image_size=[512,288]", "data.mask_size=[128,72]"]
SEED = 4  # a tiny set whose test sequence holds people (seed 3's holds none)


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> tuple[Path, dict[str, np.ndarray]]:
    """``images/<seq>/<seq>_<i>.jpg`` + ``points.csv`` with a split column, from the tiny
    synthetic set; returns the root and the test split's GT by stem."""
    base = tmp_path_factory.mktemp("points_csv")
    synthetic = make_tiny_data(base, {"seed": SEED}) / "synthetic"
    root = base / "folder"
    rows, test_gt = [["image", "x", "y", "split"]], {}
    for split in ("train", "val", "test"):
        for sequence in (synthetic / f"{split}.txt").read_text().split():
            images = sorted((synthetic / "images" / sequence).glob("*.jpg"))
            for i, image in enumerate(images):
                name = f"{sequence}/{sequence}_{i}.jpg"  # names off every built-in pattern
                (root / "images" / sequence).mkdir(parents=True, exist_ok=True)
                shutil.copy(image, root / "images" / name)
                points = read_points(synthetic / "labels" / sequence / f"{image.stem}.txt")
                rows += [[name, repr(float(x)), repr(float(y)), split] for x, y in points]
                rows += [] if len(points) else [[name, "", "", split]]
                if split == "test":
                    test_gt[f"{sequence}_{i}"] = points.astype(np.float64)
    with (root / "points.csv").open("w", newline="") as handle:
        csv.writer(handle).writerows(rows)
    assert sum(len(p) for p in test_gt.values()) > 0
    return root, test_gt


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory) -> Path:
    """A randomly initialised ResNet-18 + Pixel Distill x4 checkpoint."""
    import torch

    import dotloc
    from dotloc.checkpoint import save_model_checkpoint

    torch.manual_seed(0)
    model = dotloc.build_model("resnet18", stem="pd", factor=4)
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    extraction = {"threshold": 0.05, "kernel": 3, "offset": 0.0, "refine": None}
    save_model_checkpoint(
        path, model, {"mean": [0.4] * 3, "std": [0.2] * 3}, extra={"extraction": extraction}
    )
    return path


def data_args(root: Path) -> list[str]:
    return ["data=points_csv", f"data.root={root}", "data.num_workers=0", *SIZE]


def test_trains_with_fast_dev_run(folder, tmp_path: Path) -> None:
    root, test_gt = folder
    run_dir = tmp_path / "run"
    generic = [
        o for o in tiny_overrides(tmp_path, run_dir)
        if o != "data=synthetic" and not o.startswith("data.synthetic.")
    ]
    args = [*generic, *data_args(root), "trainer.fast_dev_run=true", f"hydra.run.dir={run_dir}"]
    result = run_script("train.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["n_images"] == len(test_gt)
    assert metrics["n_gt"] == sum(len(p) for p in test_gt.values())


def test_evaluates_a_checkpoint(folder, checkpoint: Path, tmp_path: Path) -> None:
    root, test_gt = folder
    run_dir = tmp_path / "eval"
    args = [f"ckpt={checkpoint}", *data_args(root), "progress=false", f"hydra.run.dir={run_dir}"]
    result = run_script("eval.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    written = sorted(p.name for p in (run_dir / "predictions").glob("*_loc.txt"))
    assert written == sorted(f"{stem}_loc.txt" for stem in test_gt)
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["n_images"] == len(test_gt)
    assert metrics["n_gt"] == sum(len(p) for p in test_gt.values())
    assert metrics["run"]["dataset"] == "points_csv"


def test_scores_prediction_files_without_name_parsing(folder, tmp_path: Path) -> None:
    root, test_gt = folder
    preds = tmp_path / "preds"
    preds.mkdir()
    for stem, points in test_gt.items():  # the GT itself: every point found, L-AP 100
        conf = 0.9 - 0.001 * np.arange(len(points))
        (preds / f"{stem}_loc.txt").write_text(
            "".join(f"{x!r} {y!r} {c!r}\n" for (x, y), c in zip(points.tolist(), conf.tolist()))
        )
    run_dir = tmp_path / "scored"
    result = run_script("eval.py", [f"preds={preds}", *data_args(root), f"hydra.run.dir={run_dir}"])
    assert result.returncode == 0, result.stderr[-3000:]
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["n_images"] == len(test_gt)
    assert metrics["lmap"] == pytest.approx(100.0)


def test_predicts_on_the_folder(folder, checkpoint: Path, tmp_path: Path) -> None:
    root, _ = folder
    out = tmp_path / "predicted"
    args = [
        f"ckpt={checkpoint}", f"input={root / 'images'}", f"out={out}", "device=cpu",
        "progress=false", "outputs.overlays=false", "workers=0",
    ]
    result = run_script("predict.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    with (out / "counts.csv").open() as handle:
        counted = list(csv.DictReader(handle))
    assert len(counted) == len(list((root / "images").rglob("*.jpg")))
