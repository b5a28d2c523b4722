"""Every split a training reads is checked before it starts: an empty val split, an empty
train split or an empty test sequence folder stop it before an epoch is trained (and before the
run directory gets a record), with a message naming the split file or folder."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from dotloc.errors import DataError
from dotloc.training.train_task import train

from .conftest import compose_train, train_overrides


def _data(reliability_data: Path, tmp_path: Path) -> tuple[Path, Path]:
    """A copy of the reliability data (the data directory and its dataset root)."""
    data_dir = tmp_path / "data"
    shutil.copytree(reliability_data, data_dir)
    return data_dir, data_dir / "synthetic"


def _nothing_trained(run_dir: Path) -> bool:
    written = {p.name for p in run_dir.iterdir()} if run_dir.is_dir() else set()
    return written <= {".lock"}


def test_an_empty_val_split_stops_before_the_first_epoch(reliability_data, tmp_path, one_thread) -> None:
    data_dir, root = _data(reliability_data, tmp_path)
    (root / "val.txt").write_text("")
    run_dir = tmp_path / "run"
    cfg = compose_train(train_overrides(data_dir, run_dir), run_dir)
    with pytest.raises(
        DataError,
        match=r"The val split has no frames \(.*/val\.txt\)\. Training validates every epoch on it",
    ):
        train(cfg)
    assert _nothing_trained(run_dir)


def test_an_empty_train_split_is_named(reliability_data, tmp_path, one_thread) -> None:
    data_dir, root = _data(reliability_data, tmp_path)
    (root / "train.txt").write_text("\n")
    run_dir = tmp_path / "run"
    with pytest.raises(DataError, match=r"The train split has no frames \(.*/train\.txt\)"):
        train(compose_train(train_overrides(data_dir, run_dir), run_dir))
    assert _nothing_trained(run_dir)


def test_an_empty_test_sequence_folder_stops_before_training(
    reliability_data, tmp_path, one_thread
) -> None:
    data_dir, root = _data(reliability_data, tmp_path)
    with open(root / "test.txt", "a") as handle:
        handle.write("9999\n")
    (root / "images" / "9999").mkdir()
    run_dir = tmp_path / "run"
    cfg = compose_train(train_overrides(data_dir, run_dir), run_dir)
    with pytest.raises(
        DataError, match=r"test\.txt, line 2: sequence folder .*/images/9999 holds no images"
    ):
        train(cfg)
    assert _nothing_trained(run_dir)  # before: reported only after the whole training

    # test=false reads no test split, so the same data trains
    cfg = compose_train([*train_overrides(data_dir, run_dir, epochs=1), "test=false"], run_dir)
    assert train(cfg) == {}
    assert (run_dir / "checkpoints" / "last.ckpt").is_file()
    assert not (run_dir / "metrics.json").exists()
