"""Reading and writing dotloc checkpoints safely.

A dotloc checkpoint (written by training or by ``src/convert.py``) holds ``state_dict`` with
``network.``-prefixed keys and ``hyper_parameters`` with the network's ``model`` config, its
``normalization`` and its ``readout``. It loads with ``torch.load(weights_only=True)``: nothing
in it runs code. Files that need full unpickling, such as the authors' published checkpoints,
are refused here with a message pointing to the one documented path that unpickles them,
:func:`dotloc.models.official.load_official_checkpoint` (or ``src/convert.py``).

Writes are atomic: the file is written next to its target and renamed over it, so a crash while
saving leaves the previous checkpoint intact.
"""

from __future__ import annotations

import os
import pickle
import tempfile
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
        with __import__("contextlib").suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def read_checkpoint(path: str | os.PathLike, map_location: Any = "cpu") -> dict[str, Any]:
    """Load a checkpoint dict with ``weights_only=True``; refuse files that need unpickling."""
    path = Path(path).expanduser()
    if not path.is_file():
        raise CheckpointError(f"Checkpoint {path} does not exist.")
    try:
        ckpt = torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as err:
        raise CheckpointError(
            f"{path} holds pickled Python objects, so it cannot be loaded safely "
            f"(weights_only=True). If it is one of the authors' published checkpoints and you trust "
            f"it, convert it once: `python src/convert.py official={path} out=model.ckpt` (or call "
            f"dotloc.load_official_checkpoint), which unpickles it deliberately."
        ) from err
    except Exception as err:  # truncated, not a torch file, ...
        raise CheckpointError(f"Cannot read checkpoint {path}: {err}") from err
    if not isinstance(ckpt, dict) or "state_dict" not in ckpt:
        raise CheckpointError(
            f"{path} is not a dotloc or Lightning checkpoint (no 'state_dict' entry)."
        )
    return ckpt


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


def load_model(path: str | os.PathLike, map_location: Any = "cpu"):
    """Load a dotloc checkpoint (from training or ``src/convert.py``) as ``(model, hparams)``.

    The model is in eval mode with its normalisation set. Published checkpoints of the authors
    are refused with a message naming the conversion command.
    """
    from dotloc.models.factory import model_from_config

    ckpt = read_checkpoint(path, map_location)
    hparams = ckpt.get("hyper_parameters") or {}
    if "model" not in hparams:
        if "encoder_name" in hparams:
            from dotloc.models.official import model_from_official

            model, _ = model_from_official(ckpt, str(path))
            return model, dict(hparams)
        raise CheckpointError(
            f"{path} has no dotloc model config in its hyper_parameters (keys: "
            f"{sorted(hparams)[:8]}). Pass a checkpoint written by dotloc training or by "
            f"src/convert.py."
        )
    model = model_from_config(hparams["model"])
    load_network_state(model, network_state(ckpt["state_dict"]), str(path))
    norm = hparams.get("normalization") or {}
    if norm:
        model.set_normalization(norm["mean"], norm["std"])
    return model.eval(), dict(hparams)
