"""Checking and completing a training config before anything heavy starts.

The stem follows from the top-level ``pd`` switch unless ``model.stem`` is set; the reduction
factor follows from the data's image and mask sizes unless ``model.factor`` is set (then the
mask size follows from it); precision ``auto`` means 16-mixed on GPU and 32 on CPU. Wrong values
end here, with a message that lists the choices or says what to fix.
"""

from __future__ import annotations

from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf, open_dict

from dotloc.errors import ConfigError
from dotloc.losses import LOSSES
from dotloc.models.encoders import check_encoder_name
from dotloc.models.stems import STEMS


def resolve_stem(cfg: DictConfig) -> str:
    """``model.stem`` if set, else ``pd`` when ``pd=true`` and ``interpolate`` when false."""
    stem = cfg.model.get("stem")
    if stem is None:
        if not isinstance(cfg.pd, bool):
            raise ConfigError(f"pd must be true or false; got pd={cfg.pd!r}.")
        stem = "pd" if cfg.pd else "interpolate"
    if stem not in STEMS:
        raise ConfigError(f"Unknown model.stem {stem!r}; choose one of {', '.join(STEMS)}.")
    return stem


def resolve_factor(image_size: list[int], mask_size: list[int] | None, factor: int | None, stem: str) -> tuple[int, list[int]]:
    """The reduction factor and mask size, checked against the network input size."""
    width, height = (int(v) for v in image_size)
    if factor is None:
        if not mask_size:
            raise ConfigError("Set data.mask_size or model.factor: the reduction factor follows from them.")
        mask_w, mask_h = (int(v) for v in mask_size)
        if width % mask_w or height % mask_h or width // mask_w != height // mask_h:
            raise ConfigError(
                f"data.image_size {width}x{height} is not one integer multiple of data.mask_size "
                f"{mask_w}x{mask_h}; set sizes with one factor for both sides, or set model.factor."
            )
        factor = width // mask_w
    if not isinstance(factor, int) or factor < 1 or factor & (factor - 1) or (factor == 1 and stem != "none"):
        raise ConfigError(
            f"The reduction factor must be a power of two (>= 2 with stem {stem!r}); got {factor!r}. "
            f"Set model.factor or data.image_size / data.mask_size."
        )
    if width % factor or height % factor or width // factor < 8 or height // factor < 8:
        raise ConfigError(
            f"Factor {factor} does not fit data.image_size {width}x{height}: both sides must be "
            f"multiples of the factor and give a mask of at least 8x8 cells. Use a smaller "
            f"model.factor or a data.image_size that is a multiple of {factor}."
        )
    return factor, [width // factor, height // factor]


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
    """Check ``cfg`` and fill in stem, factor, mask size and precision (in place; returned)."""
    stem = resolve_stem(cfg)
    check_encoder_name(cfg.encoder.name)
    if cfg.loss.name not in LOSSES:
        raise ConfigError(f"Unknown loss {cfg.loss.name!r}; choose one of {', '.join(LOSSES)} (loss=pdl).")
    factor, mask_size = resolve_factor(
        list(cfg.data.image_size), list(cfg.data.get("mask_size") or []) or None, cfg.model.get("factor"), stem
    )
    offset_weight = float(cfg.loss.get("offset_weight", 0.0) or 0.0)
    with open_dict(cfg):
        if offset_weight > 0:
            cfg.model.offset_head = True  # the offset term needs the head
        cfg.model.stem = stem
        cfg.model.factor = factor
        cfg.data.mask_size = mask_size
        cfg.trainer.precision = resolve_precision(cfg.trainer.get("precision"))
        cfg.trainer.sync_batchnorm = resolve_sync_batchnorm(
            cfg.trainer.get("sync_batchnorm"), cfg.trainer.get("accelerator")
        )
    return cfg


def model_arguments(cfg: DictConfig) -> dict[str, Any]:
    """Arguments of :func:`dotloc.build_model` from a resolved config."""
    model = OmegaConf.to_container(cfg.model, resolve=True)
    model["encoder"] = cfg.encoder.name
    model["encoder_weights"] = cfg.encoder.get("weights")
    return model
