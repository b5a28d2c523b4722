"""EMA of the weights through Lightning's ``WeightAveraging`` callback.

Validation and every checkpoint use the averaged weights (``state_dict`` holds the average,
``current_model_state`` the raw weights, as Lightning writes them), so the checkpoint chosen by
``val/lmap`` is the averaged model, and ``eval.py`` / ``predict.py`` load it like any other.
"""

from __future__ import annotations

from typing import Any

import lightning.pytorch as pl
from lightning.pytorch.callbacks import WeightAveraging
from torch.optim.swa_utils import get_ema_multi_avg_fn

from dotloc.errors import ConfigError


class EMAWeightAveraging(WeightAveraging):
    """Exponential moving average ``w_ema = decay * w_ema + (1 - decay) * w`` after every step.

    Args:
        decay: weight of the old average per optimiser step, in [0, 1).
        start_step: optimiser steps to wait before averaging starts (the first update copies
            the weights), so that the random initialisation does not linger in the average.
    """

    def __init__(self, decay: float = 0.999, start_step: int = 0, **kwargs: Any) -> None:
        if not 0.0 <= float(decay) < 1.0:
            raise ConfigError(f"callbacks.ema.decay must be in [0, 1), got {decay!r}")
        if int(start_step) < 0:
            raise ConfigError(f"callbacks.ema.start_step must be >= 0, got {start_step!r}")
        super().__init__(multi_avg_fn=get_ema_multi_avg_fn(float(decay)), **kwargs)
        self.decay = float(decay)
        self.start_step = int(start_step)

    def should_update(self, step_idx: int | None = None, epoch_idx: int | None = None) -> bool:
        """Update after every optimiser step from ``start_step`` on, never at epoch ends."""
        return step_idx is not None and step_idx >= self.start_step

    def on_load_checkpoint(self, trainer: pl.Trainer, pl_module: pl.LightningModule,
                           checkpoint: dict[str, Any]) -> None:
        """Restore the raw weights only when resuming a fit.

        Lightning's callback keeps its average model after ``fit``, so without this a
        ``trainer.test(ckpt_path=best)`` after training would load the raw weights
        (``current_model_state``) into the module and test them instead of the average.
        """
        if trainer.state.fn == "fit":
            super().on_load_checkpoint(trainer, pl_module, checkpoint)
