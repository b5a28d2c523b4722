"""Loading the authors' published checkpoints (PyTorch Lightning files).

Their ``state_dict`` keys start with ``network.`` and follow the same module names as
:class:`~dotloc.models.DotNet` (``pre``, ``encoder``, ``decoder``, ``segmentation_head``). Their
network also holds heads on the two coarsest decoder levels that it never uses; those keys are
skipped. ``hyper_parameters`` give the encoder, the stem (``spatial_mode``: ``pixel`` = PD,
``interpolate``), the loss (``dot`` = PDL, ``mse``), and the image and mask sizes, from which the
reduction factor follows.
"""

from __future__ import annotations

import os
import pickle
import warnings
from pathlib import Path
from typing import Any

import torch

from dotloc.checkpoint import load_network_state, network_state
from dotloc.errors import CheckpointError
from dotloc.models.dot_unet import DotNet

SPATIAL_MODES = {"pixel": "pd", "interpolate": "interpolate", "none": "none"}
LOSSES = {"dot": "pdl", "mse": "mse"}

#: Normalisation of the published models, by training dataset (RGB in 0..1).
NORMALIZATION = {
    "upcount": {
        "mean": [0.44356189, 0.44594052, 0.41271554],
        "std": [0.21697577, 0.20454077, 0.21697334],
    },
    "dronecrowd": {
        "mean": [0.38051389, 0.38728308, 0.37517634],
        "std": [0.23425215, 0.2339074, 0.24194536],
    },
}


def _read_official(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise CheckpointError(f"Checkpoint {path} does not exist.")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        warnings.warn(
            f"{path} pickles Python objects beside its tensors (Lightning's AttributeDict "
            f"hyper-parameters, callback states), so weights_only=True cannot read it; loading it "
            f"with full unpickling. Only do this with files from a source you trust.",
            stacklevel=3,
        )
    except Exception as err:
        raise CheckpointError(f"Cannot read checkpoint {path}: {err}") from err
    try:
        return torch.load(path, map_location="cpu", weights_only=False)
    except Exception as err:
        raise CheckpointError(f"Cannot read checkpoint {path}: {err}") from err


def official_architecture(hparams: dict[str, Any], source: str = "checkpoint") -> dict[str, Any]:
    """Translate the authors' ``hyper_parameters`` into :class:`DotNet` arguments."""
    try:
        mode = hparams["spatial_mode"]
        image_w, image_h = (int(v) for v in hparams["image_size"])
        mask_w, mask_h = (int(v) for v in hparams["mask_size"])
        encoder = hparams["encoder_name"]
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(
            f"{source}: hyper_parameters lack {err} (need encoder_name, spatial_mode, image_size, "
            f"mask_size); is this one of the authors' checkpoints?"
        ) from err
    if mode not in SPATIAL_MODES:
        raise CheckpointError(f"{source}: unknown spatial_mode {mode!r}; known: {sorted(SPATIAL_MODES)}.")
    if image_w % mask_w or image_h % mask_h or image_w // mask_w != image_h // mask_h:
        raise CheckpointError(
            f"{source}: image_size {image_w}x{image_h} is not an integer multiple of mask_size "
            f"{mask_w}x{mask_h} with one factor for both sides."
        )
    loss = hparams.get("loss_function", "dot")
    return {
        "encoder": encoder,
        "stem": SPATIAL_MODES[mode],
        "factor": image_w // mask_w,
        "in_channels": int(hparams.get("input_channels", 3)),
        "classes": int(hparams.get("output_channels", 1)),
        "readout": "mse" if LOSSES.get(loss, "pdl") == "mse" else "sigmoid",
    }


def guess_dataset(hparams: dict[str, Any]) -> str:
    """'upcount' for 4K-trained models, 'dronecrowd' for Full HD ones."""
    width = int(hparams.get("image_size", (1920, 1088))[0])
    return "upcount" if width >= 3000 else "dronecrowd"


def model_from_official(
    ckpt: dict[str, Any], source: str, dataset: str | None = None
) -> tuple[DotNet, dict[str, Any]]:
    """Build and fill a :class:`DotNet` from an already read official checkpoint dict."""
    hparams = dict(ckpt.get("hyper_parameters") or {})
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
    path: str | os.PathLike, dataset: str | None = None
) -> tuple[DotNet, dict[str, Any]]:
    """Load one of the authors' published checkpoints as ``(model, hyper_parameters)``.

    The model is in eval mode; ``model(x)[0]`` is the authors' main-head output for the
    normalised input ``x`` (already at their ``image_size``, e.g. 3840x2176), at their mask size.
    ``dataset`` (``upcount`` or ``dronecrowd``) picks the normalisation stored on the model; by
    default it follows from the image size. The two unused coarse heads are skipped.

    These files pickle Python objects, so they are read with full unpickling (with a warning):
    load only files you trust. ``src/convert.py`` turns one into a dotloc checkpoint that loads
    with ``weights_only=True``.
    """
    path = Path(path).expanduser()
    return model_from_official(_read_official(path), str(path), dataset)


def convert_official_checkpoint(
    path: str | os.PathLike, out: str | os.PathLike, dataset: str | None = None
) -> dict[str, Any]:
    """Convert a published checkpoint into a dotloc checkpoint (loads with ``weights_only=True``).

    Returns the hyper-parameters written. The authors' own hyper-parameters are kept under
    ``official`` (converted to plain Python types).
    """
    from dotloc.checkpoint import save_model_checkpoint

    model, hparams = load_official_checkpoint(path, dataset)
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
