"""Checking and completing a training config before anything heavy starts.

The ``model`` node instantiates the network (``hydra.utils.instantiate(cfg.model)``, its
``_target_`` the builder :func:`dotloc.build_model`); its ``encoder`` and ``encoder_weights``
follow the ``encoder`` group (``encoder=mit_b2``, ``encoder.name=...``, ``encoder.weights=...``)
through interpolations, and a model node saved without them (a run of an earlier dotloc, resumed)
gets them here. The stem follows from the top-level ``pd`` switch (the design card's shortcut; read here and
nowhere else) unless ``model.stem`` is set; the reduction factor follows from the data's image
and mask sizes unless ``model.factor`` is set (then the mask size follows from it), both checked
by :mod:`dotloc.models.reduction`; the loss adds what it needs of the network (PDL's offset
head); the network's readout follows the loss unless ``model.readout`` is set; precision ``auto`` means
16-mixed on GPU and 32 on CPU. Wrong values end here, with a
message that lists the choices or says what to fix.
"""

from __future__ import annotations

from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf, open_dict

from dotloc.errors import ConfigError
from dotloc.losses import loss_network_options, loss_readout
from dotloc.models.encoders import check_encoder_name
from dotloc.models.reduction import check_factor, check_stem, factor_from_sizes, mask_size_for

#: The smallest mask side a training run accepts, in cells.
MIN_MASK_CELLS = 8

#: The builder ``model._target_`` names (conf/model/dot.yaml).
MODEL_TARGET = "dotloc.models.build_model"
#: Targets that build the Dot network: a checkpoint stores ``DotNet.config`` and rebuilds from it.
MODEL_TARGETS = (
    MODEL_TARGET,
    "dotloc.build_model",
    "dotloc.models.factory.build_model",
    "dotloc.models.DotNet",
    "dotloc.models.dot_unet.DotNet",
)
#: Model settings taken from the ``encoder`` group: model key -> encoder key.
ENCODER_KEYS = {"encoder": "name", "encoder_weights": "weights"}


def complete_model_node(cfg: DictConfig) -> None:
    """Give ``cfg.model`` the target and encoder interpolations of conf/model/dot.yaml where it
    lacks them (a config saved before the model node carried them); in place."""
    with open_dict(cfg):
        if "_target_" not in cfg.model:
            cfg.model._target_ = MODEL_TARGET
        for key, source in ENCODER_KEYS.items():
            if key not in cfg.model:
                cfg.model[key] = f"${{oc.select:encoder.{source},null}}"


def check_model_node(cfg: DictConfig) -> None:
    """Refuse a model target other than the Dot network's builder, and a ``model.encoder`` /
    ``model.encoder_weights`` set apart from the ``encoder`` group (run records read that)."""
    target = cfg.model.get("_target_")
    if target not in MODEL_TARGETS:
        raise ConfigError(
            f"model._target_ is {target!r}; a training run builds the Dot network: use "
            f"{MODEL_TARGET} (or dotloc.models.DotNet) and choose the variant with model=... "
            f"or model.<setting>=..."
        )
    for key, source in ENCODER_KEYS.items():
        value, chosen = cfg.model.get(key), cfg.encoder.get(source)
        if value != chosen:
            raise ConfigError(
                f"model.{key} is {value!r} but encoder.{source} is {chosen!r}; choose the encoder "
                f"with encoder=<name> (conf/encoder/) or encoder.{source}=..., and model.{key} "
                f"follows it."
            )


def resolve_stem(cfg: DictConfig) -> str:
    """``model.stem`` if set, else ``pd`` when ``pd=true`` and ``interpolate`` when false."""
    stem = cfg.model.get("stem")
    if stem is None:
        if not isinstance(cfg.pd, bool):
            raise ConfigError(f"pd must be true or false; got pd={cfg.pd!r}.")
        stem = "pd" if cfg.pd else "interpolate"
    return check_stem(stem, "model.stem")


def resolve_factor(image_size: list[int], mask_size: list[int] | None, factor: int | None, stem: str) -> tuple[int, list[int]]:
    """The reduction factor and mask size, checked against the network input size."""
    if factor is None:
        if not mask_size:
            raise ConfigError("Set data.mask_size or model.factor: the reduction factor follows from them.")
        factor = factor_from_sizes(image_size, mask_size)
    factor = check_factor(factor, stem)
    return factor, mask_size_for(image_size, factor, "data.image_size", MIN_MASK_CELLS, " or a smaller model.factor")


def resolve_precision(precision: Any) -> Any:
    """``auto``: 16-mixed on CUDA, 32-true elsewhere; anything else is passed to Lightning."""
    if precision in (None, "auto"):
        return "16-mixed" if torch.cuda.is_available() else "32-true"
    return precision


def resolve_sync_batchnorm(sync_batchnorm: Any, accelerator: Any) -> bool:
    """``trainer.sync_batchnorm`` (trainer=ddp turns it on) where it works: PyTorch's SyncBatchNorm
    needs CUDA, so CPU processes (``trainer.accelerator=cpu``, gloo) keep per-process statistics."""
    auto = accelerator in (None, "auto")
    on_gpu = accelerator in ("gpu", "cuda") or (auto and torch.cuda.is_available())
    return bool(sync_batchnorm) and on_gpu


def resolve_train_config(cfg: DictConfig) -> DictConfig:
    """Check ``cfg`` and fill in stem, factor, readout, mask size and precision (in place;
    returned)."""
    complete_model_node(cfg)
    check_model_node(cfg)
    stem = resolve_stem(cfg)
    check_encoder_name(cfg.encoder.name)
    loss = OmegaConf.to_container(cfg.loss, resolve=True)
    loss_name = loss.pop("name", None)
    needs = loss_network_options(loss_name, **loss)  # e.g. PDL's offset head
    factor, mask_size = resolve_factor(
        list(cfg.data.image_size), list(cfg.data.get("mask_size") or []) or None, cfg.model.get("factor"), stem
    )
    with open_dict(cfg):
        cfg.model.merge_with(needs)
        cfg.model.stem = stem
        cfg.model.factor = factor
        if cfg.model.get("readout") is None:
            cfg.model.readout = loss_readout(loss_name)
        cfg.data.mask_size = mask_size
        cfg.trainer.precision = resolve_precision(cfg.trainer.get("precision"))
        cfg.trainer.sync_batchnorm = resolve_sync_batchnorm(
            cfg.trainer.get("sync_batchnorm"), cfg.trainer.get("accelerator")
        )
    return cfg


def model_arguments(cfg: DictConfig) -> dict[str, Any]:
    """Arguments of :func:`dotloc.build_model` from a resolved config: the ``model`` node that
    ``instantiate(cfg.model)`` calls its target with (encoder and weights included)."""
    model = OmegaConf.to_container(cfg.model, resolve=True)
    model.pop("_target_", None)
    return model
