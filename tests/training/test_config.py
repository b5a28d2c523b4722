"""Training configs: stem and factor resolution, and clear errors for wrong values."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from dotloc.errors import ConfigError
from dotloc.training.config import (
    model_arguments,
    resolve_factor,
    resolve_precision,
    resolve_train_config,
)

from .conftest import compose_train


def test_pd_switch_picks_the_stem_and_sizes_give_the_factor(tmp_path) -> None:
    cfg = resolve_train_config(compose_train(["pd=false"], tmp_path))
    assert cfg.model.stem == "interpolate" and cfg.model.factor == 4
    cfg = resolve_train_config(compose_train(["pd=true", "data=upcount"], tmp_path))
    assert cfg.model.stem == "pd" and cfg.model.factor == 4 and list(cfg.data.mask_size) == [960, 544]
    cfg = resolve_train_config(compose_train(["data=dronecrowd"], tmp_path))
    assert cfg.model.factor == 2


def test_factor_override_sets_the_mask_size(tmp_path) -> None:
    cfg = resolve_train_config(compose_train(["data=upcount", "model.factor=8"], tmp_path))
    assert list(cfg.data.mask_size) == [480, 272]


def test_explicit_stem_wins_over_pd(tmp_path) -> None:
    cfg = resolve_train_config(compose_train(["model.stem=none", "model.factor=2"], tmp_path))
    assert cfg.model.stem == "none"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["encoder.name=resnet19"], "Unknown encoder 'resnet19'"),
        (["model.factor=3"], "power of two"),
        (["model.factor=64"], "does not fit data.image_size 512x288"),
        (["data.mask_size=[100,72]"], "not one integer multiple"),
        (["model.stem=bilinear"], "Unknown model.stem 'bilinear'"),
        (["pd=maybe"], "pd must be true or false"),
    ],
)
def test_wrong_values_raise_clear_errors(tmp_path, overrides, message) -> None:
    with pytest.raises(ConfigError, match=message):
        resolve_train_config(compose_train(overrides, tmp_path))


def test_unknown_group_option_lists_the_choices(tmp_path) -> None:
    from hydra.errors import MissingConfigException

    with pytest.raises(MissingConfigException) as info:
        compose_train(["loss=l1"], tmp_path)
    assert "mse" in str(info.value) and "pdl" in str(info.value)


def test_precision_follows_the_hardware() -> None:
    import torch

    assert resolve_precision("auto") == ("16-mixed" if torch.cuda.is_available() else "32-true")
    assert resolve_precision("bf16-mixed") == "bf16-mixed"


def test_factor_from_sizes() -> None:
    assert resolve_factor([3840, 2176], [960, 544], None, "pd") == (4, [960, 544])
    assert resolve_factor([1920, 1088], None, 2, "interpolate") == (2, [960, 544])
    with pytest.raises(ConfigError, match="Set data.mask_size or model.factor"):
        resolve_factor([1920, 1088], None, None, "pd")


def test_every_experiment_config_composes(tmp_path) -> None:
    for name in ("quickstart", "upcount_paper", "dronecrowd_paper", "cross_dataset"):
        cfg = resolve_train_config(compose_train([f"experiment={name}"], tmp_path))
        assert cfg.experiment_name == name
        OmegaConf.to_container(cfg, resolve=True)  # every interpolation resolves


def test_model_group_holds_the_network(tmp_path) -> None:
    cfg = resolve_train_config(compose_train(["model=stemless", "data=dronecrowd"], tmp_path))
    assert cfg.model.stem == "none" and cfg.model.factor == 1 and list(cfg.data.mask_size) == [1920, 1088]
    assert list(cfg.model.decoder_channels) == [256, 128, 64, 32, 16]  # the rest is model=dot's
    cfg = resolve_train_config(compose_train(["model.pad_mode=zeros", "pd=false"], tmp_path))
    assert cfg.model.pad_mode == "zeros" and cfg.model.stem == "interpolate"


def test_the_loss_adds_what_it_needs_of_the_network(tmp_path) -> None:
    assert resolve_train_config(compose_train([], tmp_path)).model.offset_head is False
    cfg = resolve_train_config(compose_train(["loss.offset_weight=1.0"], tmp_path))
    assert cfg.model.offset_head is True


# --- the model node instantiates the network ------------------------------------------------

SMALL = ["encoder=resnet18", "encoder.weights=null", "model.decoder_channels=[32,16,16,8,8]"]


def test_instantiating_the_model_node_gives_the_trained_network(tmp_path) -> None:
    from types import SimpleNamespace

    from hydra.utils import instantiate

    from dotloc.models import DotNet
    from dotloc.training.train_task import build_module

    cfg = resolve_train_config(compose_train([*SMALL, "pd=false", "loss=mse"], tmp_path))
    network = instantiate(cfg.model, _convert_="all")
    assert isinstance(network, DotNet)
    assert network.config["encoder"] == "resnet18" and network.config["stem"] == "interpolate"
    assert network.config["readout"] == "mse"  # from the loss
    stats = SimpleNamespace(mean=[0.4, 0.4, 0.4], std=[0.2, 0.2, 0.2])
    assert build_module(cfg, stats).network.config == network.config


@pytest.mark.parametrize(
    ("overrides", "encoder", "weights", "stem"),
    [
        ([], "mit_b2", "imagenet", "pd"),
        (["encoder=mit_b0", "pd=false"], "mit_b0", "imagenet", "interpolate"),
        (["encoder.name=tu-resnet10t", "encoder.weights=null"], "tu-resnet10t", None, "pd"),
        (["experiment=quickstart"], "resnet18", None, "pd"),
        (["ablation=mse"], "mit_b2", "imagenet", "interpolate"),
    ],
)
def test_encoder_and_pd_choices_reach_the_model_node(
    tmp_path, overrides, encoder, weights, stem
) -> None:
    args = model_arguments(resolve_train_config(compose_train(overrides, tmp_path)))
    assert (args["encoder"], args["encoder_weights"], args["stem"]) == (encoder, weights, stem)
    assert "_target_" not in args


def test_a_model_node_saved_without_target_or_encoder_is_completed(tmp_path) -> None:
    """A run saved before the model node carried them (its config.yaml, resumed) resolves."""
    saved = OmegaConf.to_container(compose_train(["encoder=resnet50", "pd=false"], tmp_path))
    for key in ("_target_", "encoder", "encoder_weights", "readout"):
        del saved["model"][key]
    cfg = resolve_train_config(OmegaConf.create(saved))
    assert cfg.model._target_ == "dotloc.models.build_model"
    args = model_arguments(cfg)
    assert args["encoder"] == "resnet50" and args["encoder_weights"] == "imagenet"
    assert args["stem"] == "interpolate" and args["readout"] == "sigmoid"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["model.encoder=resnet50"], "model.encoder is 'resnet50' but encoder.name is 'mit_b2'"),
        (["model.encoder_weights=null"], "choose the encoder with encoder=<name>"),
        (["model._target_=torch.nn.Identity"], "a training run builds the Dot network"),
    ],
)
def test_a_model_node_apart_from_the_encoder_group_is_refused(tmp_path, overrides, message):
    with pytest.raises(ConfigError, match=message):
        resolve_train_config(compose_train(overrides, tmp_path))
