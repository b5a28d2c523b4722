"""``last.ckpt`` after every validation, as ``resume=`` needs it; the best checkpoint slim.

Lightning 2.6's ``ModelCheckpoint(save_last=True)`` writes ``last.ckpt`` only when it also saved a
top-k checkpoint in that step, so with a monitored metric that did not improve, ``last.ckpt``
stays at the best epoch: a run resumed after a crash would silently go back to it and redo (or
lose) every epoch since. :class:`EveryEpochCheckpoint` writes ``last.ckpt`` after every
validation, whether or not the monitored metric improved.

With ``save_weights_only=True`` the checkpoints a user keeps (the top-k, ``best-*.ckpt``) hold
the weights and the hyper-parameters only (``state_dict``, ``hyper_parameters``, epoch and
step), about a third of a full one with AdamW's two moments per weight, while ``last.ckpt``
keeps the whole training state (optimiser, schedule, loops, callbacks) that ``resume=`` needs.
The slim file is cut from a full dump, so callbacks that change what is saved still do (the
EMA callback puts the averaged weights into ``state_dict``).
"""

from __future__ import annotations

from typing import Any

import lightning as L
from lightning.pytorch.callbacks import ModelCheckpoint

from dotloc.errors import ConfigError

#: What a slim checkpoint keeps of Lightning's full one.
SLIM_KEYS = ("state_dict", "hyper_parameters", "hparams_name", "hparams_type", "epoch",
             "global_step", "pytorch-lightning_version")


def slim_checkpoint(checkpoint: dict[str, Any]) -> dict[str, Any]:
    """The weights, hyper-parameters, epoch and step of a full Lightning checkpoint."""
    return {key: checkpoint[key] for key in SLIM_KEYS if key in checkpoint}


class EveryEpochCheckpoint(ModelCheckpoint):
    """A :class:`ModelCheckpoint` whose ``save_last`` means: after every validation, and whose
    ``save_weights_only`` applies to the top-k checkpoints only (``last.ckpt`` stays whole)."""

    def __init__(self, *args: Any, save_weights_only: bool = False, **kwargs: Any) -> None:
        super().__init__(*args, save_weights_only=False, **kwargs)
        if save_weights_only and self.save_last == "link":
            raise ConfigError(
                "callbacks.model_checkpoint: save_last=link would make last.ckpt a link to a "
                "weights-only checkpoint, which cannot resume a run; use save_last=true."
            )
        self.best_weights_only = bool(save_weights_only)
        self._saving_last = False

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        """Lightning's saving at the end of a training epoch, then ``last.ckpt`` if it did not."""
        super().on_train_epoch_end(trainer, pl_module)
        if self._should_save_on_train_epoch_end(trainer):
            self._save_last_if_missed(trainer)

    def on_validation_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        """Lightning's saving at the end of validation, then ``last.ckpt`` if it did not."""
        super().on_validation_end(trainer, pl_module)
        if not self._should_save_on_train_epoch_end(trainer):
            self._save_last_if_missed(trainer)

    def _save_last_if_missed(self, trainer: L.Trainer) -> None:
        # skipped: fast_dev_run, sanity check, not fitting, or already saved at this step
        if self.save_last and not self._should_skip_saving_checkpoint(trainer):
            self._save_last_checkpoint(trainer, self._monitor_candidates(trainer))

    def _save_last_checkpoint(self, trainer: L.Trainer, monitor_candidates: dict) -> None:
        self._saving_last = True
        try:
            super()._save_last_checkpoint(trainer, monitor_candidates)
        finally:
            self._saving_last = False

    def _save_checkpoint(self, trainer: L.Trainer, filepath: str) -> None:
        """Lightning's save, or for a top-k file with ``save_weights_only`` its slim cut."""
        if self._saving_last or not self.best_weights_only:
            super()._save_checkpoint(trainer, filepath)
            return
        # a full dump first, so that every callback's on_save_checkpoint runs (EMA's weights)
        full = trainer._checkpoint_connector.dump_checkpoint(weights_only=False)
        trainer.strategy.save_checkpoint(slim_checkpoint(full), filepath)
        trainer.strategy.barrier("EveryEpochCheckpoint._save_checkpoint")
        self._last_global_step_saved = trainer.global_step
        self._last_checkpoint_saved = filepath
        if trainer.is_global_zero:
            for logger in trainer.loggers:
                logger.after_save_checkpoint(self)
