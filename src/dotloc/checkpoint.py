"""Reading and writing dotloc checkpoints safely.

A dotloc checkpoint (written by training or by ``src/convert.py``) holds ``state_dict`` with
``network.``-prefixed keys and ``hyper_parameters`` with the network's ``model`` config, its
``normalization`` and its ``readout``. It loads with ``torch.load(weights_only=True)``: nothing
in it runs code. A file that fails that load is inspected without unpickling
(``torch.serialization.get_unsafe_globals_in_checkpoint``) and the refusal says what it is: one
of the authors' published checkpoints (its objects are only those of the allow-list
:data:`dotloc.checkpoint_allow_list.PUBLISHED_GLOBALS` and its keys are the published layout) is sent
to ``src/convert.py``; a file that pickles anything else is named for what it would run; a file
that is no PyTorch archive is said to be none. Everything read is checked before use: the
structure, the model config (:func:`dotloc.models.factory.check_model_config`) and the
normalisation (:func:`check_normalization`).

Writes are atomic: the file is written next to its target and renamed over it, so a crash while
saving leaves the previous checkpoint intact.
"""

from __future__ import annotations

import logging
import os
import pickle
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path
from typing import Any

import torch

from dotloc.checkpoint_allow_list import is_published_layout, load_allow_listed, unsafe_globals
from dotloc.checkpoint_format import (
    FORMAT,
    atomic_torch_save,
    check_finite,
    check_normalization,
    check_structure,
    load_network_state,
    network_state,
    not_a_checkpoint,
    save_model_checkpoint,
)
from dotloc.errors import CheckpointError
from dotloc.models.factory import check_model_config, model_from_config
from dotloc.models.official import model_from_official

log = logging.getLogger(__name__)

# Re-exported: the file-level helpers live in dotloc.checkpoint_format, below the models.
__all__ = [
    "FORMAT",
    "allowing_nonfinite",
    "atomic_torch_save",
    "check_finite",
    "check_normalization",
    "check_structure",
    "load_model",
    "load_network_state",
    "network_state",
    "not_a_checkpoint",
    "read_checkpoint",
    "save_model_checkpoint",
]


#: Whether :func:`load_model` accepts NaN / inf weights (a program's ``allow_nonfinite=true``,
#: set by :func:`dotloc.cli.hydra_entry` for the whole task).
_ALLOW_NONFINITE: ContextVar[bool] = ContextVar("dotloc_allow_nonfinite", default=False)


@contextmanager
def allowing_nonfinite(allow: bool = True) -> Iterator[None]:
    """Within the block, :func:`load_model` loads checkpoints with NaN / inf weights (with a
    warning) when ``allow`` is true, instead of refusing them."""
    token = _ALLOW_NONFINITE.set(bool(allow))
    try:
        yield
    finally:
        _ALLOW_NONFINITE.reset(token)


def nonfinite_allowed() -> bool:
    """Whether NaN / inf weights are accepted here (see :func:`allowing_nonfinite`)."""
    return _ALLOW_NONFINITE.get()


def read_checkpoint(path: str | os.PathLike, map_location: Any = "cpu") -> dict[str, Any]:
    """Load a checkpoint dict with ``weights_only=True``; refuse files that need unpickling.

    A refused file is told apart (see module docs); the structure is checked: a dict with a
    ``state_dict`` of tensors and, if present, a dict of ``hyper_parameters``.
    """
    path = Path(path).expanduser()
    if not path.is_file():
        raise CheckpointError(f"Checkpoint {path} does not exist.")
    try:
        ckpt = torch.load(path, map_location=map_location, weights_only=True)
    except pickle.UnpicklingError as err:
        ckpt = _allow_listed_dotloc(path, map_location, err)
    except Exception as err:  # truncated, not a torch file, ...
        raise not_a_checkpoint(path, err) from err
    check_structure(ckpt, str(path))
    return ckpt


def _allow_listed_dotloc(path: Path, map_location: Any, err: Exception) -> dict[str, Any]:
    """A dotloc checkpoint whose hyper-parameters hold omegaconf containers loads through the
    allow-list; every other file that needs unpickling is refused with what it is."""
    names = unsafe_globals(path)
    if names is None:
        raise not_a_checkpoint(path, err) from err
    unknown = names["unknown"]
    if unknown:
        raise CheckpointError(
            f"{path} pickles Python objects that no published or dotloc checkpoint holds "
            f"({', '.join(unknown[:6])}{', ...' if len(unknown) > 6 else ''}); loading it "
            "without weights_only would run them, so it was not unpickled (it may be a "
            "malicious file). It is not a checkpoint dotloc can load: pass one written by "
            "dotloc."
        ) from err
    ckpt = load_allow_listed(path, map_location)
    hparams = ckpt.get("hyper_parameters") if isinstance(ckpt, dict) else None
    if isinstance(hparams, Mapping) and "model" in hparams:
        return ckpt  # dotloc's own layout; only allow-listed containers, nothing ran
    if is_published_layout(ckpt):
        arch = ", ".join(f"{k} {hparams.get(k)!s}" for k in ("encoder_name", "spatial_mode"))
        raise CheckpointError(
            f"{path} is one of the authors' published checkpoints (a PyTorch Lightning file: "
            f"{arch}). Convert it once into a dotloc checkpoint: `python src/convert.py "
            f"official={path} out=model.ckpt` (or dotloc.load_official_checkpoint), which reads "
            "it through an allow-list of exactly the classes published files hold (Lightning's "
            "AttributeDict, omegaconf containers; no code runs), then pass model.ckpt."
        ) from err
    keys = sorted(hparams)[:8] if isinstance(hparams, Mapping) else None
    raise CheckpointError(
        f"{path} is a PyTorch Lightning checkpoint (it pickles only Lightning / omegaconf "
        f"containers), but not in the layout of dotloc's or the published checkpoints "
        f"(hyper_parameters keys: {keys}; neither a dotloc 'model' config nor encoder_name, "
        "spatial_mode, image_size and mask_size). Pass a checkpoint written by dotloc."
    ) from err


def load_model(
    path: str | os.PathLike, map_location: Any = "cpu", allow_nonfinite: bool | None = None
):
    """Load a dotloc checkpoint (from training or ``src/convert.py``) as ``(model, hparams)``.

    The model is in eval mode with its normalisation set. Published checkpoints of the authors
    are refused with a message naming the conversion command; so are weights with NaN or inf
    values (a diverged run), unless ``allow_nonfinite`` (None: :func:`nonfinite_allowed`).
    """
    ckpt = read_checkpoint(path, map_location)
    allow = nonfinite_allowed() if allow_nonfinite is None else bool(allow_nonfinite)
    try:
        check_finite(ckpt["state_dict"], str(path))
    except CheckpointError as err:
        if not allow:
            raise
        log.warning("allow_nonfinite=true: loading it anyway. %s", err)
    hparams = ckpt.get("hyper_parameters") or {}
    if "model" not in hparams:
        if "encoder_name" in hparams:
            model, _ = model_from_official(ckpt, str(path))
            return model, dict(hparams)
        raise CheckpointError(
            f"{path} has no dotloc model config in its hyper_parameters (keys: "
            f"{sorted(hparams)[:8]}). Pass a checkpoint written by dotloc training or by "
            f"src/convert.py."
        )
    check_model_config(hparams["model"], str(path))  # before building anything
    channels = hparams["model"].get("in_channels", 3)
    norm = check_normalization(hparams.get("normalization"), channels, str(path))
    model = model_from_config(hparams["model"], source=str(path))
    load_network_state(model, network_state(ckpt["state_dict"]), str(path))
    model.set_normalization(norm["mean"], norm["std"])
    return model.eval(), dict(hparams)
