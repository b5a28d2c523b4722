"""A training on the synthetic set is tested on its training styles and on held-out ones."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import pytest

from dotloc.evaluation.frames_file import frames_file_name, read_frames
from dotloc.evaluation.lap import evaluate_lap
from dotloc.training.train_task import train

from .conftest import TINY_SYNTHETIC, compose_train, tiny_overrides

SEED = 4  # a tiny set whose test and held-out sequences both hold people (as many, since v4)


@pytest.fixture(scope="module")
def tiny_data(tmp_path_factory) -> Path:
    """The tiny synthetic set of tests/training with another seed."""
    from dotloc.data.synthetic import ensure_synthetic

    data_dir = tmp_path_factory.mktemp("data")
    options = {"preset": "small", **TINY_SYNTHETIC, "seed": SEED}
    ensure_synthetic(data_dir / "synthetic", options, workers=1, progress=False)
    return data_dir


def overrides_for(data_dir: Path, run_dir: Path) -> list[str]:
    return [
        "experiment=quickstart",
        *tiny_overrides(data_dir, run_dir),
        f"data.synthetic.seed={SEED}",
        "trainer.fast_dev_run=true",
    ]


def people(root: Path, split: str) -> int:
    """Label rows (people) over the sequences of ``split`` (the tiny set's splits fit one batch)."""
    return sum(
        len(path.read_text().splitlines())
        for sequence in (root / f"{split}.txt").read_text().split()
        for path in (root / "labels" / sequence).glob("*.txt")
    )


def test_quickstart_tests_in_style_and_held_out(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    overrides = overrides_for(tiny_data, run_dir)
    results = train(compose_train(overrides, run_dir))
    root = tiny_data / "synthetic"
    metrics = json.loads((run_dir / "metrics.json").read_text())
    held = metrics["test_held_out"]
    # each test scored its own split: in-style test.txt, held-out test_held_out.txt
    assert metrics["n_gt"] == people(root, "test") and held["n_gt"] == people(root, "test_held_out")
    assert people(root, "test") > 0
    # the frames files hold each test's own sequences and score to its metrics
    for name, split, doc in (("test", "test", metrics), ("test_held_out", "test_held_out", held)):
        frames = read_frames(run_dir / frames_file_name(name))
        sequences = (root / f"{split}.txt").read_text().split()
        assert len(frames) == sum(len(list((root / "labels" / q).glob("*.txt"))) for q in sequences)
        assert sum(len(f.gt) for f in frames) == people(root, split)
        assert evaluate_lap(frames).lmap == pytest.approx(doc["lmap"])
        # each frame keeps its size (what relative thresholds need), as src/eval.py's frames do
        sizes = {cv2.imread(str(p)).shape[1::-1] for q in sequences for p in (root / "images" / q).iterdir()}
        assert {f.image_size for f in frames} == sizes
    assert not set((root / "test.txt").read_text().split()) & set((root / "test_held_out.txt").read_text().split())
    assert 0.0 <= held["lmap"] <= 100.0 and set(held) >= {"lmap", "ap", "f1@5", "mae"}
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "finished"
    assert record["test_held_out"]["lmap"] == held["lmap"] == results["test_held_out"]["lmap"]
    assert record["test"]["lmap"] == metrics["lmap"]


def test_held_out_styles_can_be_the_only_test(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    overrides = [*overrides_for(tiny_data, run_dir), "data.test_styles=held_out"]
    train(compose_train(overrides, run_dir))
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert "test_held_out" not in metrics  # tested once, on the held-out split as asked
    assert metrics["n_gt"] == people(tiny_data / "synthetic", "test_held_out")
