"""Non-finite weights stop a training and never reach a checkpoint.

The training step refuses a NaN or infinite loss (``nonfinite=raise``, see
:class:`~dotloc.training.module.DotModule`); but an optimiser step on an infinite gradient can
turn the weights NaN while the loss of that step was still finite, and the epoch's checkpoint
would then replace the last good ``last.ckpt`` with NaN weights. :class:`NonFiniteGuard`
checks the weights after every optimiser step and every state about to be saved, and stops
the training with a :class:`~dotloc.errors.NonFiniteLossError` naming the epoch, the step and
the tensor: the checkpoints already written stay as they were. It also refuses to restore
(``resume=``, the test of the best checkpoint) a Lightning checkpoint holding NaN weights.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import lightning as L
import torch
from lightning.pytorch.callbacks import Callback

from dotloc.checkpoint_format import check_finite
from dotloc.errors import NonFiniteLossError


def first_nonfinite(named: Iterable[tuple[str, torch.Tensor]]) -> str | None:
    """The name of the first floating-point tensor of ``named`` with a NaN or inf, or None."""
    for name, tensor in named:
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            return name
    return None


class NonFiniteGuard(Callback):
    """Stops training when the weights turn non-finite, before any checkpoint holds them."""

    def __init__(self, every_n_steps: int = 1) -> None:
        self.every_n_steps = max(1, int(every_n_steps))

    def _stop(self, trainer: L.Trainer, name: str, where: str) -> None:
        callback = trainer.checkpoint_callback
        saved = getattr(callback, "last_model_path", "") or getattr(callback, "best_model_path", "")
        kept = (
            f"the checkpoints written before are kept (last: {saved})"
            if saved
            else "no checkpoint holds them"
        )
        raise NonFiniteLossError(
            f"The weights turned non-finite (NaN or inf in {name!r}) at epoch "
            f"{trainer.current_epoch}, step {trainer.global_step}, {where}; {kept}. Lower "
            f"optimizer.lr, set trainer.gradient_clip_val (e.g. 1.0), or continue from the last "
            f"good checkpoint with resume=<run dir>."
        )

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, outputs: Any, batch: Any,
        batch_idx: int,
    ) -> None:
        if trainer.global_step % self.every_n_steps:
            return
        name = first_nonfinite(pl_module.named_parameters())
        if name is not None:
            self._stop(trainer, name, "after the optimiser step")

    def on_save_checkpoint(
        self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]
    ) -> None:
        name = first_nonfinite((checkpoint.get("state_dict") or {}).items())
        if name is not None:  # raising here keeps the file on disk unchanged
            self._stop(trainer, name, "while saving a checkpoint (not written)")

    def on_load_checkpoint(
        self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]
    ) -> None:
        check_finite(checkpoint.get("state_dict") or {}, str(trainer.ckpt_path or "the checkpoint"))
