"""init_weights=<checkpoint>: a training starts from a model's weights (fine-tuning)."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest
import torch

from dotloc.checkpoint_format import atomic_torch_save, weights_only
from dotloc.errors import CheckpointError
from dotloc.training.config import model_arguments, resolve_train_config
from dotloc.training.init_weights import load_initial_weights
from dotloc.training.module import DotModule
from dotloc.training.train_task import train

from .conftest import ROOT, compose_train, tiny_overrides


def tiny_module(seed: int, channels=(32, 16, 16, 8, 8), mean: float = 0.4) -> DotModule:
    torch.manual_seed(seed)
    return DotModule(
        model={"encoder": "resnet18", "encoder_weights": None, "stem": "none", "factor": 1,
               "decoder_channels": list(channels)},
        loss={"name": "pdl"},
        optimizer={"lr": 1e-3},
        scheduler={"name": "none"},
        extraction={"threshold": 0.2, "kernel": 3, "offset": 0.0, "refine": None},
        evaluation={"mode": "toolkit"},
        normalization={"mean": [mean] * 3, "std": [0.2] * 3},
        image_size=[64, 64],
        mask_size=[64, 64],
    )


def save(module: DotModule, path: Path, half: bool = False) -> Path:
    ckpt = {"state_dict": module.state_dict(), "hyper_parameters": dict(module.hparams)}
    atomic_torch_save(weights_only(ckpt, half=half), path)
    return path


def test_weights_of_another_run_are_loaded(tmp_path: Path) -> None:
    source, target = tiny_module(0), tiny_module(1)
    first = next(iter(source.network.state_dict()))
    assert not torch.equal(source.network.state_dict()[first], target.network.state_dict()[first])
    hparams = load_initial_weights(target, save(source, tmp_path / "a.ckpt"))
    assert hparams["model"]["encoder"] == "resnet18"
    for key, value in source.network.state_dict().items():
        assert torch.equal(target.network.state_dict()[key], value), key


def test_float16_weights_are_cast_to_the_networks_dtype(tmp_path: Path) -> None:
    source, target = tiny_module(0), tiny_module(1)
    load_initial_weights(target, save(source, tmp_path / "a.fp16.ckpt", half=True))
    for key, value in source.network.state_dict().items():
        got = target.network.state_dict()[key]
        assert got.dtype == value.dtype, key
        if value.is_floating_point():
            assert torch.allclose(got, value.half().to(value.dtype)), key


def test_another_architecture_and_a_missing_file_are_named(tmp_path: Path) -> None:
    path = save(tiny_module(0), tmp_path / "a.ckpt")
    with pytest.raises(CheckpointError, match=r"init_weights=.*a\.ckpt.*shape mismatches"):
        load_initial_weights(tiny_module(1, channels=(32, 16, 16, 8, 4)), path)
    with pytest.raises(CheckpointError, match=r"init_weights=.*nothing\.ckpt.*does not exist"):
        load_initial_weights(tiny_module(1), tmp_path / "nothing.ckpt")
    atomic_torch_save({"state_dict": {"other.w": torch.zeros(1)}}, tmp_path / "b.ckpt")
    with pytest.raises(CheckpointError, match="holds no network weights"):
        load_initial_weights(tiny_module(1), tmp_path / "b.ckpt")


def test_other_input_statistics_are_warned_about(tmp_path: Path, caplog) -> None:
    path = save(tiny_module(0, mean=0.5), tmp_path / "a.ckpt")
    with caplog.at_level(logging.WARNING, logger="dotloc.training.init_weights"):
        load_initial_weights(tiny_module(1, mean=0.4), path)
    assert "normalisation mean [0.5, 0.5, 0.5]" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="dotloc.training.init_weights"):
        load_initial_weights(tiny_module(1, mean=0.5), path)
    assert "normalisation" not in caplog.text


def test_training_refuses_a_bad_init_weights_before_writing_a_record(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    overrides = ["experiment=quickstart", *tiny_overrides(tiny_data, run_dir),
                 "trainer.fast_dev_run=true", f"init_weights={tmp_path / 'missing.ckpt'}"]
    with pytest.raises(CheckpointError, match="init_weights=.*missing.ckpt.*does not exist"):
        train(compose_train(overrides, run_dir))
    assert not (run_dir / "config.yaml").exists() and not (run_dir / "run.json").exists()


@pytest.mark.parametrize("experiment", ["synthetic_reference_continued", "synthetic_reference_sparse"])
def test_the_second_stage_recipes_fit_the_committed_reference(experiment, tmp_path) -> None:
    cfg = resolve_train_config(compose_train(
        [f"experiment={experiment}", f"paths.root_dir={ROOT}", "encoder.weights=null"], tmp_path
    ))
    assert cfg.init_weights == "latest" and cfg.seed == 7 and cfg.trainer.max_epochs == 40
    assert cfg.optimizer.lr == pytest.approx(1.5e-4)
    sparse = experiment.endswith("sparse")
    assert cfg.data.stream.empty_fraction == (0.3 if sparse else 0.1)
    module = DotModule(
        model=model_arguments(cfg), loss=dict(cfg.loss), optimizer={"lr": 1e-3},
        scheduler={"name": "none"}, extraction=dict(cfg.extraction), evaluation={"mode": "toolkit"},
        normalization={"mean": [0.4] * 3, "std": [0.2] * 3},
        image_size=list(cfg.data.image_size), mask_size=list(cfg.data.mask_size),
    )
    # the recipe's network is the committed reference's (its weights start another stage)
    load_initial_weights(module, ROOT / "results/synthetic_reference/synthetic_reference.fp16.ckpt")


@pytest.mark.parametrize("experiment", ["synthetic_reference_third", "synthetic_reference_hard"])
def test_the_third_stage_recipes(experiment, tmp_path) -> None:
    cfg = resolve_train_config(compose_train(
        [f"experiment={experiment}", f"paths.root_dir={ROOT}", "encoder.weights=null"], tmp_path
    ))
    assert cfg.init_weights == "latest" and cfg.experiment_name == experiment
    hard = experiment.endswith("hard")
    assert cfg.data.stream.hard_negatives == (3.0 if hard else 0.0)
    assert cfg.data.stream.distractor_density == 1.5
    assert cfg.seed == 11 and cfg.trainer.max_epochs == 36
    assert cfg.optimizer.lr == pytest.approx(1.5e-4)
