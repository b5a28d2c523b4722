"""EMA of the weights: the average is what validation, checkpoints and the test see."""

from __future__ import annotations

from pathlib import Path

import lightning.pytorch as pl
import pytest
import torch
from hydra.utils import instantiate

from dotloc.errors import ConfigError
from dotloc.training.ema import EMAWeightAveraging
from dotloc.training.last_checkpoint import EveryEpochCheckpoint

from .conftest import compose_train, tiny_overrides


class _Line(pl.LightningModule):
    """One weight, loss = w, SGD lr 0.1: the weight after step t is w0 - 0.1 t."""

    def __init__(self) -> None:
        super().__init__()
        self.w = torch.nn.Parameter(torch.tensor([1.0]))
        self.tested: list[float] = []
        self.validated: list[float] = []

    def training_step(self, batch, batch_idx):
        return self.w.sum()

    def validation_step(self, batch, batch_idx):
        self.validated.append(float(self.w.detach()))

    def test_step(self, batch, batch_idx):
        self.tested.append(float(self.w.detach()))

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.1)

    def train_dataloader(self):
        return torch.utils.data.DataLoader(torch.zeros(6, 1), batch_size=1)

    def val_dataloader(self):
        return torch.utils.data.DataLoader(torch.zeros(1, 1), batch_size=1)

    def test_dataloader(self):
        return torch.utils.data.DataLoader(torch.zeros(1, 1), batch_size=1)


def _fit(tmp_path: Path, decay: float, start_step: int):
    """Fit one epoch of 6 steps; ``tmp_path/last.ckpt`` is written after validation, as in training."""
    module = _Line()
    ema = EMAWeightAveraging(decay=decay, start_step=start_step)
    saver = EveryEpochCheckpoint(dirpath=tmp_path, save_last=True, save_top_k=0)
    trainer = pl.Trainer(max_epochs=1, logger=False, enable_progress_bar=False, callbacks=[ema, saver], num_sanity_val_steps=0,
                         default_root_dir=tmp_path, enable_model_summary=False)
    trainer.fit(module)
    return module, trainer


def test_average_by_hand(tmp_path: Path) -> None:
    decay, start = 0.5, 2
    module, _ = _fit(tmp_path, decay, start)
    raw = [1.0 - 0.1 * t for t in range(1, 7)]  # weight after each of the 6 steps
    average = raw[start]  # the first update (step index 2) copies the weight
    for w in raw[start + 1:]:
        average = decay * average + (1 - decay) * w
    assert module.validated == [pytest.approx(average, abs=1e-6)]  # validation sees the average
    # after fit the module holds the average (Lightning copies it in at train end)
    assert float(module.w.detach()) == pytest.approx(average, abs=1e-6)
    saved = torch.load(tmp_path / "last.ckpt", weights_only=True)  # written during the fit
    assert float(saved["state_dict"]["w"]) == pytest.approx(average, abs=1e-6)
    assert float(saved["current_model_state"]["w"]) == pytest.approx(raw[-1], abs=1e-6)


def test_test_after_fit_uses_the_average_not_the_raw_weights(tmp_path: Path) -> None:
    module, trainer = _fit(tmp_path, 0.5, 0)
    saved = torch.load(tmp_path / "last.ckpt", weights_only=True)
    raw, average = float(saved["current_model_state"]["w"]), float(saved["state_dict"]["w"])
    assert abs(raw - average) > 1e-3
    with torch.no_grad():
        module.w.fill_(raw)  # whatever the module holds, the test loads the checkpoint's average
    trainer.test(module, ckpt_path=str(tmp_path / "last.ckpt"), weights_only=True, verbose=False)
    assert module.tested == [pytest.approx(average, abs=1e-6)]


@pytest.mark.parametrize("kwargs,match", [({"decay": 1.0}, "decay"), ({"start_step": -1}, "start_step")])
def test_bad_options_are_config_errors(kwargs, match) -> None:
    with pytest.raises(ConfigError, match=match):
        EMAWeightAveraging(**kwargs)


def test_callbacks_group_adds_ema(tmp_path: Path) -> None:
    cfg = compose_train([*tiny_overrides(tmp_path, tmp_path / "run"), "callbacks=[default,ema]"], tmp_path / "run")
    assert "model_checkpoint" in cfg.callbacks  # the defaults stay
    callback = instantiate(cfg.callbacks.ema)
    assert isinstance(callback, EMAWeightAveraging) and callback.decay == 0.999


def test_stable_recipe_experiment(tmp_path: Path) -> None:
    cfg = compose_train([*tiny_overrides(tmp_path, tmp_path / "run"), "experiment=quickstart_stable"], tmp_path / "run")
    assert cfg.scheduler.name == "warmup_cosine" and cfg.scheduler.warmup_epochs == 1
    assert cfg.callbacks.ema._target_.endswith("EMAWeightAveraging")
    assert cfg.callbacks.ema.decay == 0.97  # sized for the quickstart's 960 steps
    assert cfg.data.train_crop == [512, 256]  # the rest is the quickstart
