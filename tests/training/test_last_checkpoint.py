"""last.ckpt is written after every validation, also when the monitored metric did not improve."""

from __future__ import annotations

import lightning as L
import torch
from torch.utils.data import DataLoader, TensorDataset

from dotloc.training.last_checkpoint import EveryEpochCheckpoint


class _Constant(L.LightningModule):
    """A linear model whose validation metric never improves after the first epoch."""

    def __init__(self) -> None:
        super().__init__()
        self.layer = torch.nn.Linear(2, 1)

    def training_step(self, batch, batch_idx):
        return self.layer(batch[0]).pow(2).mean()

    def validation_step(self, batch, batch_idx):
        self.log("val/score", 1.0 - self.current_epoch)  # best at epoch 0, then worse

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.1)


def _loader() -> DataLoader:
    return DataLoader(TensorDataset(torch.randn(4, 2)), batch_size=2)


def test_last_follows_the_run_while_best_stays(tmp_path) -> None:
    checkpoint = EveryEpochCheckpoint(
        dirpath=tmp_path, filename="best", monitor="val/score", mode="max", save_top_k=1, save_last=True
    )
    trainer = L.Trainer(
        max_epochs=3, callbacks=[checkpoint], logger=False, enable_progress_bar=False,
        enable_model_summary=False, accelerator="cpu", num_sanity_val_steps=0,
    )
    trainer.fit(_Constant(), _loader(), _loader())
    last = torch.load(tmp_path / "last.ckpt", weights_only=False)
    best = torch.load(tmp_path / "best.ckpt", weights_only=False)
    assert (best["epoch"], best["global_step"]) == (0, 2)
    assert (last["epoch"], last["global_step"]) == (2, 6)  # Lightning's own save_last: (0, 2)


def _fit(tmp_path, epochs: int, callbacks: list, ckpt_path=None) -> L.Trainer:
    trainer = L.Trainer(
        max_epochs=epochs, callbacks=callbacks, logger=False, enable_progress_bar=False,
        enable_model_summary=False, accelerator="cpu", num_sanity_val_steps=0,
    )
    module = _Constant()
    module.save_hyperparameters({"model": {"name": "linear"}})
    trainer.fit(module, _loader(), _loader(), ckpt_path=ckpt_path)
    return trainer


def _slim_callback(tmp_path) -> EveryEpochCheckpoint:
    return EveryEpochCheckpoint(
        dirpath=tmp_path, filename="best", monitor="val/score", mode="max", save_top_k=1,
        save_last=True, save_weights_only=True,
    )


def test_the_best_checkpoint_is_weights_and_hyper_parameters_and_last_can_resume(tmp_path) -> None:
    _fit(tmp_path, 2, [_slim_callback(tmp_path)])
    best = torch.load(tmp_path / "best.ckpt", weights_only=False)
    last = torch.load(tmp_path / "last.ckpt", weights_only=False)
    assert set(best) == {"state_dict", "hyper_parameters", "hparams_name", "epoch", "global_step",
                         "pytorch-lightning_version"}
    assert best["hyper_parameters"] == {"model": {"name": "linear"}}
    assert (best["epoch"], best["global_step"]) == (0, 2)
    assert {"optimizer_states", "lr_schedulers", "loops", "callbacks"} <= set(last)
    # last.ckpt resumes the fit: two more epochs from step 4
    resumed = _fit(tmp_path / "resumed", 4, [_slim_callback(tmp_path / "resumed")],
                   ckpt_path=tmp_path / "last.ckpt")
    assert resumed.global_step == 8
    # the slim best checkpoint tests like a full one
    tester = L.Trainer(logger=False, enable_progress_bar=False, accelerator="cpu")
    tester.validate(_Constant(), _loader(), ckpt_path=tmp_path / "best.ckpt", weights_only=True)


def test_the_slim_checkpoint_holds_the_ema_weights(tmp_path) -> None:
    from dotloc.training.ema import EMAWeightAveraging

    _fit(tmp_path, 1, [_slim_callback(tmp_path), EMAWeightAveraging(decay=0.5)])
    best = torch.load(tmp_path / "best.ckpt", weights_only=False)
    last = torch.load(tmp_path / "last.ckpt", weights_only=False)  # the same step, full
    assert best["global_step"] == last["global_step"] == 2
    for key, value in last["state_dict"].items():
        assert torch.equal(best["state_dict"][key], value)  # the average
    raw = last["current_model_state"]
    assert any(not torch.equal(raw[k], v) for k, v in best["state_dict"].items())


def test_a_linked_last_checkpoint_is_refused_with_weights_only(tmp_path) -> None:
    import pytest

    from dotloc.errors import ConfigError

    with pytest.raises(ConfigError, match="save_last=link would make last.ckpt a link"):
        EveryEpochCheckpoint(dirpath=tmp_path, save_last="link", save_weights_only=True)
