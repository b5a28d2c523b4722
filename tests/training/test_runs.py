"""End-to-end training runs on tiny data: the README commands, every experiment config, records."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dotloc.evaluation.scores import summary_keys
from dotloc.training.train_task import train
from tests.data.trees import write_dronecrowd, write_upcount

from .conftest import compose_train, run_script, tiny_overrides

METRIC_KEYS = {"mode", "lmap", "ap", "f1@5", "precision@5", "recall@5", "mae", "rmse", "nmae", "n_images", "n_gt", "n_pred"}


def check_run_dir(run_dir: Path) -> dict:
    """The records every run writes; returns metrics.json."""
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "finished", record
    assert set(record["test"]) == set(summary_keys())  # the registry's summary of the test
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert METRIC_KEYS <= set(metrics)
    assert set(metrics["ap"]) == {str(t) for t in range(1, 26)}
    assert all(0.0 <= v <= 100.0 for v in metrics["ap"].values())
    assert metrics["n_images"] > 0
    assert (run_dir / "config.yaml").is_file()
    return metrics


@pytest.mark.parametrize(
    "command",
    [
        ["encoder=mit_b2", "loss=pdl", "pd=true"],
        ["encoder=resnet50", "loss=mse", "pd=false"],
        ["experiment=quickstart"],
    ],
    ids=["paper-model", "resnet50-mse-interpolate", "quickstart"],
)
def test_readme_training_commands(tiny_data, tmp_path, command) -> None:
    run_dir = tmp_path / "run"
    args = [*command, *tiny_overrides(tiny_data, run_dir), "trainer.fast_dev_run=true", f"hydra.run.dir={run_dir}"]
    result = run_script("train.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    check_run_dir(run_dir)
    record = json.loads((run_dir / "run.json").read_text())
    encoder = {"experiment=quickstart": "resnet18"}.get(command[0], command[0].split("=")[1])
    assert record["encoder"] == encoder
    assert record["pd"] is ("pd=false" not in command)


def tiny_real_trees(root: Path) -> tuple[Path, Path]:
    """UP-COUNT and DroneCrowd trees of 256x128 frames with a few points."""
    pts = [[[20.0, 30.0], [100.0, 60.0], [200.5, 90.0]], [], [[5.0, 5.0]]]
    upcount = write_upcount(
        root / "upcount",
        {"train": {"0002": pts, "0003": pts}, "val": {"0005": pts}, "test": {"0007": pts}},
        size=(256, 128),
    )
    dronecrowd = write_dronecrowd(root / "dronecrowd", {"train": {1: 4, 2: 4}, "val": {3: 2}, "test": {4: 3}}, size=(256, 128))
    return upcount, dronecrowd


SMALL = ["data.image_size=[256,128]", "data.frame_size=[256,128]"]


@pytest.mark.parametrize(
    ("experiment", "extra"),
    [
        ("upcount_paper", ["data.mask_size=[64,32]"]),
        ("dronecrowd_paper", ["data.mask_size=[128,64]"]),
        ("cross_dataset", ["data.mask_size=[64,32]", "test_data.image_size=[256,128]", "test_data.frame_size=[256,128]"]),
    ],
)
def test_paper_experiment_configs_run(tmp_path, experiment: str, extra: list[str]) -> None:
    _upcount, dronecrowd = tiny_real_trees(tmp_path / "datasets")
    run_dir = tmp_path / "run"
    overrides = [
        f"experiment={experiment}", f"paths.data_dir={tmp_path / 'datasets'}", *SMALL, *extra,
        "encoder.weights=null", "logger=csv", "data.num_workers=0", "data.batch_size=2",
        "trainer.max_epochs=1", "trainer.limit_train_batches=1", "trainer.limit_val_batches=1",
        "trainer.accelerator=cpu", "callbacks.progress_bar=null",
    ]
    if experiment == "cross_dataset":
        overrides.append(f"test_data.root={dronecrowd}")
    cfg = compose_train(overrides, run_dir)
    train(cfg)
    metrics = check_run_dir(run_dir)
    if experiment == "cross_dataset":  # DroneCrowd's 3 test frames: 3 points, empty .mat, 3 points
        assert metrics["n_images"] == 3 and metrics["n_gt"] == 6
    elif experiment == "upcount_paper":  # UP-COUNT test: 3 frames, 4 points (empty frame ignored by the toolkit)
        assert metrics["n_images"] == 3 and metrics["n_gt"] == 4


def test_missing_dataset_root_says_where_to_get_it(tmp_path) -> None:
    result = run_script(
        "train.py",
        ["data=upcount", f"data.root={tmp_path / 'nowhere'}", "encoder.weights=null", "logger=csv", f"hydra.run.dir={tmp_path / 'run'}"],
    )
    assert result.returncode == 2
    assert "zenodo" in result.stderr.lower() and "nowhere" in result.stderr


def test_unknown_encoder_on_the_command_line(tmp_path) -> None:
    result = run_script("train.py", ["encoder.name=resnet19", f"hydra.run.dir={tmp_path / 'run'}"])
    assert result.returncode == 2
    assert "Unknown encoder 'resnet19'" in result.stderr and "resnet18" in result.stderr


def test_sliding_window_row_validates_and_tests_on_tiles(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    args = [
        "experiment=quickstart", "ablation=sliding_window", "data.train_crop=[128,64]",
        "evaluation.tiles=[2,2]", *tiny_overrides(tiny_data, run_dir), "trainer.fast_dev_run=true",
        f"hydra.run.dir={run_dir}",
    ]
    result = run_script("train.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    check_run_dir(run_dir)
    config = (run_dir / "config.yaml").read_text()
    assert "stem: none" in config and "tiles:" in config
    assert list((run_dir / "samples").glob("*.png"))  # the sample overlays go through the tiles too
