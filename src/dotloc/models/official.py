"""Loading the authors' published checkpoints (PyTorch Lightning files).

Their ``state_dict`` keys start with ``network.`` and follow the same module names as
:class:`~dotloc.models.DotNet` (``pre``, ``encoder``, ``decoder``, ``segmentation_head``). Their
network also holds heads on the two coarsest decoder levels that it never uses; those keys are
skipped. ``hyper_parameters`` give the encoder, the stem (``spatial_mode``: ``pixel`` = PD,
``interpolate``), the loss (``dot`` = PDL, ``mse``), and the image and mask sizes, from which the
reduction factor follows.

The files pickle a few Python containers beside their tensors (Lightning's ``AttributeDict``
around the hyper-parameters, omegaconf containers when they came from a Hydra config), so
``weights_only=True`` alone cannot read them. They are read with ``weights_only=True`` plus an
allow-list of exactly those classes, :data:`PUBLISHED_GLOBALS`: no code in a file runs. A file
that needs anything else is refused, naming what it needs; ``trust=True`` (``src/convert.py
trust=true``) unpickles it without restriction, after a warning.
"""

from __future__ import annotations

import os
import pickle
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, ListConfig, OmegaConf

from dotloc.checkpoint_allow_list import (
    PUBLISHED_GLOBALS,
    PUBLISHED_HPARAMS,
    is_published_layout,
    load_allow_listed,
    unsafe_globals,
)
from dotloc.checkpoint_format import (
    check_structure,
    load_network_state,
    network_state,
    not_a_checkpoint,
    save_model_checkpoint,
)
from dotloc.data.stats import DATASET_STATS
from dotloc.errors import CheckpointError, ConfigError
from dotloc.models.dot_unet import DotNet
from dotloc.models.reduction import factor_from_sizes

SPATIAL_MODES = {"pixel": "pd", "interpolate": "interpolate", "none": "none"}
LOSSES = {"dot": "pdl", "mse": "mse"}
__all__ = [
    "NORMALIZATION",
    "PUBLISHED_GLOBALS",
    "convert_official_checkpoint",
    "is_published_layout",
    "load_official_checkpoint",
    "model_from_official",
    "official_architecture",
]

#: Normalisation of the published models, by training dataset (RGB in 0..1): the authors'
#: statistics of :data:`dotloc.data.stats.DATASET_STATS`, as a checkpoint stores them.
NORMALIZATION = {
    name: {"mean": list(mean), "std": list(std)} for name, (mean, std) in DATASET_STATS.items()
}


def _read_official(path: Path, trust: bool = False) -> dict[str, Any]:
    if not path.is_file():
        raise CheckpointError(f"Checkpoint {path} does not exist.")
    try:
        ckpt = load_allow_listed(path)
    except pickle.UnpicklingError as err:
        names = unsafe_globals(path)
        if names is None:
            raise not_a_checkpoint(path, err) from err
        needs = ", ".join(names["unknown"][:6]) or "objects torch cannot name"
        if not trust:
            raise CheckpointError(
                f"{path} pickles objects that no published checkpoint holds ({needs}); only "
                "Lightning's AttributeDict and omegaconf containers are read from published "
                "files, so it was not unpickled and none of its code ran. If you know where it "
                "comes from and trust it, pass trust=true (python src/convert.py ... trust=true) "
                "to unpickle it without restriction, which runs whatever code it holds."
            ) from err
        warnings.warn(
            f"trust=true: {path} needs objects beyond the allow-list of published checkpoints "
            f"({needs}), so weights_only=True cannot read it; loading it with full unpickling, "
            "which runs any code it holds.",
            stacklevel=3,
        )
        try:
            ckpt = torch.load(path, map_location="cpu", weights_only=False)
        except Exception as err2:
            raise CheckpointError(f"Cannot read checkpoint {path}: {err2}") from err2
    except Exception as err:
        raise not_a_checkpoint(path, err) from err
    check_structure(ckpt, str(path))
    return {**ckpt, "hyper_parameters": _plain_hparams(ckpt.get("hyper_parameters") or {})}


def _plain_hparams(value: Any) -> Any:
    """AttributeDict and omegaconf containers as plain dicts / lists (never resolving
    interpolations, which could read environment variables)."""
    if isinstance(value, (DictConfig, ListConfig)):
        return OmegaConf.to_container(value, resolve=False)
    if isinstance(value, Mapping):
        return {k: _plain_hparams(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(_plain_hparams(v) for v in value)
    return value


def official_architecture(hparams: dict[str, Any], source: str = "checkpoint") -> dict[str, Any]:
    """Translate the authors' ``hyper_parameters`` into :class:`DotNet` arguments."""
    missing = [k for k in PUBLISHED_HPARAMS if k not in hparams]
    if missing:
        raise CheckpointError(
            f"{source}: hyper_parameters lack {missing} (need encoder_name, spatial_mode, "
            f"image_size, mask_size); is this one of the authors' checkpoints?"
        )
    mode, encoder = hparams["spatial_mode"], hparams["encoder_name"]
    image_w, image_h = _size(hparams, "image_size", source)
    mask_w, mask_h = _size(hparams, "mask_size", source)
    if not isinstance(encoder, str) or not encoder:
        raise CheckpointError(f"{source}: hyper_parameters encoder_name {encoder!r} is not a name.")
    if not isinstance(mode, str) or mode not in SPATIAL_MODES:
        raise CheckpointError(f"{source}: unknown spatial_mode {mode!r}; known: {sorted(SPATIAL_MODES)}.")
    try:
        factor = factor_from_sizes(
            (image_w, image_h), (mask_w, mask_h), "image_size", "mask_size",
            hint="the authors' checkpoints have one factor for both sides; was it edited?",
        )
    except ConfigError as err:
        raise CheckpointError(f"{source}: hyper_parameters {err}") from err
    loss = hparams.get("loss_function", "dot")
    if not isinstance(loss, str) or loss not in LOSSES:
        raise CheckpointError(
            f"{source}: hyper_parameters loss_function {loss!r} is not known; known: "
            f"{', '.join(sorted(LOSSES))}."
        )
    return {
        "encoder": encoder,
        "stem": SPATIAL_MODES[mode],
        "factor": factor,
        "in_channels": _count(hparams, "input_channels", 3, source),
        "classes": _count(hparams, "output_channels", 1, source),
        "readout": "mse" if LOSSES[loss] == "mse" else "sigmoid",
    }


def _size(hparams: dict[str, Any], key: str, source: str) -> tuple[int, int]:
    value = hparams[key]
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in value)
    ):
        raise CheckpointError(
            f"{source}: hyper_parameters {key} {value!r} is not a (width, height) of positive "
            "integers."
        )
    return int(value[0]), int(value[1])


def _count(hparams: dict[str, Any], key: str, default: int, source: str) -> int:
    value = hparams.get(key, default)
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise CheckpointError(
            f"{source}: hyper_parameters {key} {value!r} is not a positive integer."
        )
    return value


def guess_dataset(hparams: dict[str, Any]) -> str:
    """'upcount' for 4K-trained models, 'dronecrowd' for Full HD ones."""
    width = int(hparams.get("image_size", (1920, 1088))[0])  # checked by official_architecture
    return "upcount" if width >= 3000 else "dronecrowd"


def model_from_official(
    ckpt: dict[str, Any], source: str, dataset: str | None = None
) -> tuple[DotNet, dict[str, Any]]:
    """Build and fill a :class:`DotNet` from an already read official checkpoint dict."""
    check_structure(ckpt, source)
    hparams = _plain_hparams(dict(ckpt.get("hyper_parameters") or {}))
    arch = official_architecture(hparams, source)
    model = DotNet(**arch)
    state = network_state(ckpt.get("state_dict", {}))
    n_heads = len(model.segmentation_head)
    unused = tuple(f"segmentation_head.{i}." for i in range(n_heads, 16))
    state = {k: v for k, v in state.items() if not k.startswith(unused)}
    load_network_state(model, state, source)
    dataset = dataset or guess_dataset(hparams)
    if dataset not in NORMALIZATION:
        raise CheckpointError(f"dataset must be one of {sorted(NORMALIZATION)}; got {dataset!r}.")
    model.set_normalization(**NORMALIZATION[dataset])
    hparams.setdefault("dotloc", {})
    hparams["dotloc"] = {"model": dict(model.config), "normalization": NORMALIZATION[dataset], "dataset": dataset}
    return model.eval(), hparams


def load_official_checkpoint(
    path: str | os.PathLike, dataset: str | None = None, trust: bool = False
) -> tuple[DotNet, dict[str, Any]]:
    """Load one of the authors' published checkpoints as ``(model, hyper_parameters)``.

    The model is in eval mode; ``model(x)[0]`` is the authors' main-head output for the
    normalised input ``x`` (already at their ``image_size``, e.g. 3840x2176), at their mask size.
    ``dataset`` (``upcount`` or ``dronecrowd``) picks the normalisation stored on the model; by
    default it follows from the image size. The two unused coarse heads are skipped.

    These files pickle a few Python containers; they are read through the allow-list
    :data:`PUBLISHED_GLOBALS` (no code runs). A file needing more is refused unless ``trust``,
    which unpickles it without restriction (with a warning): only for files you trust.
    ``src/convert.py`` turns one into a dotloc checkpoint that loads with ``weights_only=True``.
    """
    path = Path(path).expanduser()
    return model_from_official(_read_official(path, trust), str(path), dataset)


def convert_official_checkpoint(
    path: str | os.PathLike,
    out: str | os.PathLike,
    dataset: str | None = None,
    trust: bool = False,
) -> dict[str, Any]:
    """Convert a published checkpoint into a dotloc checkpoint (loads with ``weights_only=True``).

    Returns the hyper-parameters written. The authors' own hyper-parameters are kept under
    ``official`` (converted to plain Python types). ``trust`` as for
    :func:`load_official_checkpoint`.
    """
    model, hparams = load_official_checkpoint(path, dataset, trust)
    info = hparams.pop("dotloc")
    official = {k: _plain(v) for k, v in dict(hparams).items()}
    extra = {"official": official, "dataset": info["dataset"], "source": str(path)}
    save_model_checkpoint(out, model, info["normalization"], extra=extra)
    return {"model": model.config, "normalization": info["normalization"], **extra}


def _plain(value: Any) -> Any:
    """Python builtins only, so that the converted file loads with weights_only=True."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if hasattr(value, "item"):
        return value.item()
    return str(value)
