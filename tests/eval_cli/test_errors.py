"""Bad input: which source, checkpoints, datasets; each a DotlocError with a clear message."""

from __future__ import annotations

import pytest
import torch

from dotloc.errors import CheckpointError, ConfigError, DataError
from dotloc.eval.eval_task import run_eval
from tests.eval_cli.conftest import compose_eval


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ([], "exactly one of ckpt=PATH"),
        (["ckpt=a.ckpt", "preds=somewhere"], "got ckpt=a.ckpt, preds=somewhere"),
        (["baseline=sift"], "the one baseline is blob"),
        (["preds=x", "mode=loose"], "mode='loose'"),
    ],
)
def test_config_errors(tmp_path, overrides, message):
    with pytest.raises(ConfigError, match=message):
        run_eval(compose_eval(overrides, tmp_path))


def test_missing_checkpoint(tmp_path):
    with pytest.raises(CheckpointError, match="does not exist"):
        run_eval(compose_eval([f"ckpt={tmp_path / 'none.ckpt'}"], tmp_path))


def test_checkpoint_of_another_architecture(tmp_path, tiny_ckpt):
    ckpt = torch.load(tiny_ckpt, weights_only=True)
    ckpt["hyper_parameters"]["model"]["encoder"] = "resnet34"
    path = tmp_path / "other.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match="another architecture"):
        run_eval(compose_eval([f"ckpt={path}"], tmp_path))


def test_missing_dataset_root_for_a_checkpoint(tmp_path, tiny_ckpt):
    cfg = compose_eval(
        [f"ckpt={tiny_ckpt}", "data=upcount", f"data.root={tmp_path / 'nope'}"], tmp_path
    )
    with pytest.raises(DataError, match="UP-COUNT not found"):
        run_eval(cfg)


def test_images_of_the_train_split_are_refused(tmp_path, tiny_ckpt):
    cfg = compose_eval([f"ckpt={tiny_ckpt}", "split=train"], tmp_path)
    with pytest.raises(ConfigError, match="val or test"):
        run_eval(cfg)


def test_pickled_checkpoint_points_to_convert(tmp_path):
    from lightning.fabric.utilities.data import AttributeDict

    path = tmp_path / "official.ckpt"
    # the published layout (see tests/models/official_layout.py), pickling an AttributeDict
    hparams = AttributeDict(
        encoder_name="mit_b0", spatial_mode="pixel", image_size=(128, 64), mask_size=(64, 32)
    )
    torch.save({"state_dict": {"network.w": torch.ones(1)}, "hyper_parameters": hparams}, path)
    with pytest.raises(CheckpointError, match="src/convert.py official="):
        run_eval(compose_eval([f"ckpt={path}"], tmp_path))
