"""Start a training from another model's weights (``init_weights=<checkpoint>``): fine-tuning.

The checkpoint is any dotloc model file: a training run's ``best.ckpt`` / ``last.ckpt`` or the
weights file of ``src/export.py format=weights`` (float16 weights are cast to the network's
dtype). Only the network's weights are taken; the optimiser, schedule and epoch counter start
afresh (``resume=`` continues a run instead). The configured architecture must be the
checkpoint's: a mismatch is an error that names the keys, before any file is written.

The network normalises its input with the statistics of the training data, as always; when
they differ from the ones the checkpoint was trained with, a warning says so (the first steps
adapt the network to them).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import torch

from dotloc.checkpoint import read_checkpoint
from dotloc.checkpoint_format import check_finite, load_network_state, network_state
from dotloc.errors import CheckpointError

log = logging.getLogger(__name__)


def load_initial_weights(module: torch.nn.Module, path: str | os.PathLike) -> dict:
    """Load the network weights of checkpoint ``path`` into ``module.network``.

    Returns the checkpoint's hyper-parameters. Raises :class:`CheckpointError` (naming
    ``init_weights`` and the file) for a missing or unreadable file, a checkpoint without
    network weights, NaN/inf weights or another architecture.
    """
    source = f"init_weights={Path(str(path))}"
    try:
        ckpt = read_checkpoint(str(path))
    except CheckpointError as err:
        raise CheckpointError(f"{source}: {err}") from err
    state = network_state(ckpt["state_dict"])
    if not state:
        raise CheckpointError(
            f"{source}: the checkpoint holds no network weights (no 'network.' keys); pass a "
            f"dotloc training checkpoint or a src/export.py weights file (authors' checkpoints: "
            f"convert them first with src/convert.py)."
        )
    check_finite(ckpt["state_dict"], source)
    own = module.network.state_dict()
    state = {k: v.to(own[k].dtype) if k in own else v for k, v in state.items()}
    load_network_state(module.network, state, source)
    hparams = dict(ckpt.get("hyper_parameters") or {})
    _warn_on_normalization(hparams.get("normalization"), module, source)
    log.info("%s: %d weight tensors loaded; optimiser and schedule start afresh", source, len(state))
    return hparams


def _warn_on_normalization(saved: dict | None, module: torch.nn.Module, source: str) -> None:
    """A warning when the checkpoint was trained with other input statistics than the data's."""
    current = getattr(module, "hparams", {}).get("normalization")
    if not saved or not current:
        return
    diff = max(
        abs(float(a) - float(b))
        for key in ("mean", "std")
        for a, b in zip(saved.get(key, []), current.get(key, []))
    )
    if diff > 1e-3:
        log.warning(
            "%s was trained with normalisation mean %s std %s; this training's data has mean %s "
            "std %s. The data's are used: the first steps adapt the network to them.",
            source, saved.get("mean"), saved.get("std"), current.get("mean"), current.get("std"),
        )
