"""Bad input that the tests of tests/data, tests/evaluation, tests/models and tests/training do
not already cover (docs/reliability.md lists every case and the test behind it): each ends in a
DotlocError naming the file, line or option, or in src/*.py's ``error: ...`` and exit status 2."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import scipy.io
from omegaconf import OmegaConf

from dotloc.cli import dotloc_cause, run_task
from dotloc.data.datamodule import DotDataModule
from dotloc.data.dronecrowd import DroneCrowdDataset
from dotloc.data.labels import read_mat_points, read_points
from dotloc.errors import ConfigError, DataError
from dotloc.eval.evaluate import evaluate_predictions
from dotloc.training.config import resolve_train_config
from dotloc.training.train_task import load_resume_config, train
from tests.data.trees import write_dronecrowd, write_upcount

from .conftest import compose_train, train_overrides


def test_dronecrowd_missing_split_folder_names_it(tmp_path) -> None:
    root = write_dronecrowd(tmp_path / "dc", {"train": {1: 2}, "test": {2: 2}})
    with pytest.raises(
        DataError, match=r"(?s)DroneCrowd not found at .*VisDrone.*missing folder: .*val_data"
    ):
        DroneCrowdDataset(root, "val")


def test_unknown_loss_name_lists_the_choices(tmp_path) -> None:
    with pytest.raises(ConfigError, match=r"Unknown loss 'l1'; choose one of pdl, mse"):
        resolve_train_config(compose_train(["loss.name=l1"], tmp_path))


def test_unknown_dataset_ends_with_error_and_status_2(reliability_data, tmp_path, capsys) -> None:
    cfg = compose_train(
        [*train_overrides(reliability_data, tmp_path / "run"), "data.dataset=visdrone"],
        tmp_path / "run",
    )
    with pytest.raises(SystemExit) as info:
        run_task(lambda: train(cfg))  # what src/train.py runs; Hydra's instantiate wraps the error
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: data.dataset: unknown dataset 'visdrone'; choose one of")
    assert "synthetic" in err and "Traceback" not in err


def test_unknown_dataset_group_lists_the_choices(tmp_path) -> None:
    from hydra.errors import MissingConfigException

    with pytest.raises(MissingConfigException) as info:
        compose_train(["data=visdrone"], tmp_path)
    assert all(name in str(info.value) for name in ("dronecrowd", "synthetic", "upcount"))


def test_dotloc_cause_unwraps_only_explicit_causes() -> None:
    inner = ConfigError("data.dataset: unknown")
    try:
        try:
            raise inner
        except ConfigError as err:
            raise RuntimeError("Error in call to target") from err
    except RuntimeError as wrapped:
        assert dotloc_cause(wrapped) is inner
    assert dotloc_cause(RuntimeError("a bug")) is None
    with pytest.raises(ZeroDivisionError):
        run_task(lambda: 1 / 0)  # bugs keep their traceback


def test_prediction_file_with_wrong_columns_is_named_with_its_line(tmp_path) -> None:
    root = write_upcount(tmp_path / "u", {"test": {"0001": [[[10, 10], [20, 20]]]}})
    preds = tmp_path / "preds"
    preds.mkdir()
    (preds / "0001__0000__61.5_loc.txt").write_text("10 10 0.9\n20 20\n")
    with pytest.raises(DataError, match=r"0001__0000__61.5_loc.txt:2: expected 3 columns, got 2"):
        evaluate_predictions(
            preds, {"dataset": "upcount", "root": str(root), "frame_size": [64, 48]}, "test"
        )


def test_label_coordinate_beyond_float32_is_refused(tmp_path) -> None:
    path = tmp_path / "huge.txt"
    path.write_text("1 2\n1e300 5\n")
    with pytest.raises(DataError, match=r"huge.txt, line 2: coordinate out of range"):
        read_points(path)
    scipy.io.savemat(str(tmp_path / "huge.mat"), {"image_info": np.array([[1e300, 5.0]])})
    with pytest.raises(
        DataError, match=r"huge.mat: point 0 of 'image_info' is not finite or out of range"
    ):
        read_mat_points(tmp_path / "huge.mat")


def test_complex_mat_points_are_an_unexpected_structure(tmp_path) -> None:
    scipy.io.savemat(str(tmp_path / "c.mat"), {"image_info": np.array([[1 + 2j, 3.0]])})
    with pytest.raises(DataError, match=r"c.mat: 'image_info' has an unexpected structure"):
        read_mat_points(tmp_path / "c.mat")


def test_malformed_label_row_stops_training_naming_file_and_line(
    reliability_data, tmp_path, one_thread
) -> None:
    data_dir = tmp_path / "data"
    shutil.copytree(reliability_data, data_dir)
    root = data_dir / "synthetic"
    sequence = (root / "val.txt").read_text().split()[0]
    label = sorted((root / "labels" / sequence).glob("*.txt"))[1]
    lines = label.read_text().splitlines()
    lines[2] = "12.5 oops"
    label.write_text("\n".join(lines) + "\n")
    run_dir = tmp_path / "run"
    # read in a loader worker: the DataError crosses the process boundary as a DataError
    cfg = compose_train([*train_overrides(data_dir, run_dir), "data.num_workers=1"], run_dir)
    with pytest.raises(
        DataError, match=rf"{label.name}, line 3: non-numeric value 'oops'.*\(row '12.5 oops'\)"
    ):
        train(cfg)
    assert json.loads((run_dir / "run.json").read_text())["status"] == "failed"


def test_loader_workers_keep_the_data_error(tmp_path) -> None:
    root = write_upcount(tmp_path / "u", {"val": {"0001": [[[1, 2]], [[3, 4]]]}})
    (root / "labels/0001/0001__0001__61.5.txt").write_text("1 2\nnan 4\n")
    dm = DotDataModule(
        "upcount", root, (64, 64), (16, 16), batch_size=2, num_workers=1, frame_size=(64, 48)
    )
    with pytest.raises(DataError, match=r"0001__0001__61.5.txt, line 2: NaN or inf in 'nan'"):
        next(iter(dm.val_dataloader()))


def test_resume_of_a_run_without_checkpoint_or_with_a_group_override(tmp_path) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    OmegaConf.save(
        OmegaConf.create({"paths": {"output_dir": str(run_dir)}}), run_dir / "config.yaml"
    )
    cfg = OmegaConf.create({"resume": str(run_dir)})
    with pytest.raises(
        ConfigError, match=r"last.ckpt does not exist; the run saved no checkpoint yet"
    ):
        load_resume_config(cfg, overrides=[])
    (run_dir / "checkpoints").mkdir()
    (run_dir / "checkpoints" / "last.ckpt").write_bytes(b"")
    with pytest.raises(
        ConfigError,
        match=r"only value overrides such as trainer.max_epochs=150.*\['encoder=resnet50'\]",
    ):
        load_resume_config(cfg, overrides=["encoder=resnet50", "trainer.max_epochs=5"])
    resumed, last = load_resume_config(cfg, overrides=["trainer.max_epochs=5"])
    assert (
        resumed.trainer.max_epochs == 5
        and resumed.resume == str(run_dir)
        and last.name == "last.ckpt"
    )
