"""The dotloc checkpoint file: writing it atomically and checking what a read one holds.

The layer below :mod:`dotloc.checkpoint` (which reads files and builds models) and
:mod:`dotloc.models.official` (the authors' files): plain torch, no model code, so both import it.
A dotloc checkpoint holds ``state_dict`` with ``network.``-prefixed keys and
``hyper_parameters`` with the network's ``model`` config, its ``normalization`` and its
``readout``.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from numbers import Real
from pathlib import Path
from typing import Any

import torch

from dotloc.errors import CheckpointError

FORMAT = "dotloc/1"


def atomic_torch_save(obj: Any, path: str | os.PathLike) -> None:
    """``torch.save`` to a temporary file beside ``path``, then rename it over ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            torch.save(obj, handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def not_a_checkpoint(path: Path, err: Exception) -> CheckpointError:
    """The error for a file ``torch.load`` cannot read: truncated, or no PyTorch archive."""
    with path.open("rb") as handle:
        head = handle.read(4)
    if head == b"PK\x03\x04" and not zipfile.is_zipfile(path):
        return CheckpointError(
            f"Cannot read checkpoint {path}: it is truncated or damaged (the archive has no end "
            f"record); copy it again. ({err})"
        )
    if zipfile.is_zipfile(path):
        with zipfile.ZipFile(path) as archive:
            if any(n.endswith("data.pkl") for n in archive.namelist()):
                return CheckpointError(f"Cannot read checkpoint {path}: {err}")
    return CheckpointError(
        f"{path} is not a PyTorch checkpoint: torch.save writes a zip archive holding data.pkl, "
        f"and this file ({path.stat().st_size} bytes) is none ({type(err).__name__}: "
        f"{str(err)[:120]}). Pass a .ckpt written by dotloc."
    )


def check_structure(ckpt: Any, source: str) -> None:
    """Refuse a checkpoint whose ``state_dict`` / ``hyper_parameters`` are not what they say."""
    if not isinstance(ckpt, dict) or "state_dict" not in ckpt:
        raise CheckpointError(
            f"{source} is not a dotloc or Lightning checkpoint (no 'state_dict' entry)."
        )
    state = ckpt["state_dict"]
    if not isinstance(state, Mapping):
        raise CheckpointError(
            f"{source}: its state_dict is a {type(state).__name__}, not a mapping of tensors."
        )
    for key, value in state.items():
        if not isinstance(value, torch.Tensor):
            raise CheckpointError(
                f"{source}: state_dict entry {key!r} is a {type(value).__name__}, not a tensor."
            )
    hparams = ckpt.get("hyper_parameters")
    if hparams is not None and not isinstance(hparams, Mapping):
        raise CheckpointError(
            f"{source}: its hyper_parameters is a {type(hparams).__name__}, not a mapping."
        )


def check_normalization(norm: Any, channels: int, source: str) -> dict[str, list[float]]:
    """The checkpoint's ``{"mean", "std"}`` as float lists, refused when it cannot be used:
    missing, not ``channels`` finite numbers, a std that is not positive, or the 0..255 scale."""
    if not isinstance(norm, Mapping) or not norm:
        raise CheckpointError(
            f"{source} has no normalization (the training data's mean and std) in its "
            "hyper_parameters, which every dotloc checkpoint stores: it was edited or damaged. "
            "Use the checkpoint as training wrote it."
        )
    out: dict[str, list[float]] = {}
    for key in ("mean", "std"):
        if key not in norm:
            raise CheckpointError(f"{source}: its normalization has no {key!r} (keys: {sorted(norm)}).")
        values = norm[key]
        if (
            isinstance(values, (str, bytes))
            or not isinstance(values, Sequence)
            or not all(isinstance(v, Real) and not isinstance(v, bool) for v in values)
        ):
            raise CheckpointError(
                f"{source}: normalization {key} is {values!r}; expected a list of {channels} "
                "numbers, one per input channel."
            )
        if len(values) != channels:
            raise CheckpointError(
                f"{source}: the model has {channels} input channels, but normalization {key} "
                f"has {len(values)} values ({list(values)})."
            )
        out[key] = [float(v) for v in values]
        if not all(math.isfinite(v) for v in out[key]):
            raise CheckpointError(f"{source}: normalization {key} {out[key]} is not finite.")
    mean, std = out["mean"], out["std"]
    if min(std) <= 0:
        raise CheckpointError(
            f"{source}: normalization std {std} must be positive in every channel; a std of 0 "
            "divides the input by zero and the model finds no points. The checkpoint is damaged, "
            "or its training data had a constant channel."
        )
    if max(abs(m) for m in mean) > 1.5 or max(std) > 1.5:
        raise CheckpointError(
            f"{source}: normalization mean {mean}, std {std} are on the 0..255 scale, but dotloc "
            "normalises images in 0..1: divide them by 255."
        )
    return out


def check_finite(state: Mapping[str, torch.Tensor], source: str) -> None:
    """Refuse a state dict with a NaN or infinite value in any floating-point tensor
    (parameters and buffers), naming the first such tensor and how many there are.

    Raises:
        CheckpointError: the weights diverged (a NaN model finds no points and scores 0).
    """
    bad = [
        key
        for key, value in state.items()
        if (value.is_floating_point() or value.is_complex()) and not bool(torch.isfinite(value).all())
    ]
    if not bad:
        return
    first = state[bad[0]]
    n_nan = int(torch.isnan(first).sum())
    n_inf = int(torch.isinf(first).sum())
    more = f"; {len(bad)} tensors in all are not finite (e.g. {bad[:3]})" if len(bad) > 1 else ""
    raise CheckpointError(
        f"{source}: tensor {bad[0]!r} holds {n_nan} NaN and {n_inf} infinite value(s) of "
        f"{first.numel()}{more}. The weights diverged (such a model finds no points). Use an "
        "earlier checkpoint of the run (its checkpoints/ folder), or add allow_nonfinite=true "
        "to load it anyway."
    )


def network_state(state_dict: dict[str, torch.Tensor], prefix: str = "network.") -> dict[str, torch.Tensor]:
    """The network's own entries of a LightningModule state dict, prefix removed."""
    return {k[len(prefix):]: v for k, v in state_dict.items() if k.startswith(prefix)}


def load_network_state(model: torch.nn.Module, state: dict[str, torch.Tensor], source: str) -> None:
    """``model.load_state_dict(state)`` with an error that says what does not fit."""
    own = model.state_dict()
    missing = sorted(set(own) - set(state))
    unexpected = sorted(set(state) - set(own))
    wrong = sorted(k for k in set(own) & set(state) if tuple(own[k].shape) != tuple(state[k].shape))
    if missing or unexpected or wrong:
        detail = []
        if missing:
            detail.append(f"{len(missing)} missing keys (e.g. {missing[:3]})")
        if unexpected:
            detail.append(f"{len(unexpected)} unexpected keys (e.g. {unexpected[:3]})")
        if wrong:
            k = wrong[0]
            detail.append(
                f"{len(wrong)} shape mismatches (e.g. {k}: checkpoint {tuple(state[k].shape)} vs "
                f"model {tuple(own[k].shape)})"
            )
        raise CheckpointError(
            f"The weights in {source} belong to another architecture than the one configured: "
            f"{'; '.join(detail)}. Check encoder, stem and factor (or let the checkpoint's own "
            f"hyper-parameters decide by not overriding them)."
        )
    model.load_state_dict(state)


def save_model_checkpoint(
    path: str | os.PathLike,
    model: torch.nn.Module,
    normalization: dict[str, list[float]],
    extra: dict[str, Any] | None = None,
) -> None:
    """Write ``model`` (a :class:`~dotloc.models.DotNet`) as a dotloc checkpoint, atomically."""
    hparams = {
        "format": FORMAT,
        "model": dict(model.config),
        "normalization": {k: [float(v) for v in vals] for k, vals in normalization.items()},
        "readout": model.readout,
        **(extra or {}),
    }
    state = {f"network.{k}": v.detach().cpu() for k, v in model.state_dict().items()}
    atomic_torch_save({"state_dict": state, "hyper_parameters": hparams}, path)


def weights_only(ckpt: Mapping[str, Any], half: bool = False) -> dict[str, Any]:
    """A checkpoint dict cut down to what inference needs: the network's weights (float16 with
    ``half``; a model loads them into its float32 parameters) and the hyper-parameters (model,
    normalisation, readout, extraction). Optimiser, schedulers, loops and callbacks are dropped."""
    state = {}
    for key, value in ckpt["state_dict"].items():
        if not key.startswith("network."):
            continue
        value = value.detach().cpu()
        state[key] = value.half() if half and value.is_floating_point() else value
    if not state:
        raise CheckpointError(
            "the checkpoint holds no network.* weights: pass a checkpoint written by dotloc "
            "training or by src/convert.py"
        )
    return {"state_dict": state, "hyper_parameters": dict(ckpt.get("hyper_parameters") or {})}
