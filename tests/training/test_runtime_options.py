"""Ways to run training that change no result: mixed precision, channels_last, torch.compile,
and the loader's defaults for a GPU node."""

from __future__ import annotations

import lightning as L
import pytest
import torch
from torch.utils.data import DataLoader

from dotloc.data.datamodule import MAX_AUTO_WORKERS, DotDataModule, auto_workers
from dotloc.errors import ConfigError
from dotloc.training.module import DotModule
from tests.data.trees import write_upcount


def tiny_module(**model_options) -> DotModule:
    torch.manual_seed(0)
    return DotModule(
        model={"encoder": "resnet18", "encoder_weights": None, "stem": "none", "factor": 1,
               "decoder_channels": [32, 16, 16, 8, 8], **model_options},
        loss={"name": "pdl"},
        optimizer={"lr": 1e-3},
        scheduler={"name": "none"},
        extraction={"threshold": 0.2, "kernel": 3, "offset": 0.0, "refine": None},
        evaluation={"mode": "toolkit"},
        normalization={"mean": [0.4, 0.4, 0.4], "std": [0.2, 0.2, 0.2]},
        image_size=[64, 64],
        mask_size=[64, 64],
    )


def batch() -> dict:
    torch.manual_seed(1)
    return {
        "image": torch.randn(2, 3, 64, 64),
        "points": [torch.tensor([[10.0, 12.0], [40.0, 33.0]]), torch.tensor([[20.0, 50.0]])],
        "stem": ["a", "b"],
    }


def loss_of(module: DotModule) -> torch.Tensor:
    losses, _ = module.compute_loss(batch())
    loss = losses["loss"]
    loss.backward()
    return loss.detach()


def test_channels_last_gives_the_same_loss() -> None:
    plain, nhwc = tiny_module(), tiny_module(channels_last=True)
    conv = next(m for m in nhwc.network.modules() if isinstance(m, torch.nn.Conv2d))
    assert conv.weight.is_contiguous(memory_format=torch.channels_last)
    a, b = loss_of(plain), loss_of(nhwc)
    assert torch.isfinite(b) and torch.allclose(a, b, rtol=1e-4)
    assert set(plain.state_dict()) == set(nhwc.state_dict())


@pytest.mark.slow
def test_compile_runs_a_step_and_keeps_the_checkpoint_keys() -> None:
    plain, compiled = tiny_module(), tiny_module(compile=True)
    a, b = loss_of(plain), loss_of(compiled)
    assert torch.isfinite(b) and torch.allclose(a, b, rtol=1e-3)
    assert set(plain.state_dict()) == set(compiled.state_dict())


def test_model_flags_are_checked() -> None:
    with pytest.raises(ConfigError, match="model.channels_last: must be true or false"):
        tiny_module(channels_last="yes")


class Batches(torch.utils.data.Dataset):
    def __len__(self) -> int:
        return 2

    def __getitem__(self, index: int) -> dict:
        return batch()


@pytest.mark.parametrize("precision", ["bf16-mixed", "16-mixed"])
def test_mixed_precision_steps_on_the_cpu(precision: str) -> None:
    """bf16-mixed runs on the CPU; Lightning runs 16-mixed there as bf16-mixed (fp16 autocast
    is a GPU feature), so on a CPU both test the same path, on a GPU benchmarks/gpu_check.py."""
    module = tiny_module()
    losses = []
    original = module.compute_loss

    def recording(b):
        out = original(b)
        losses.append(out[0]["loss"].detach().float())
        return out

    module.compute_loss = recording
    trainer = L.Trainer(
        accelerator="cpu", precision=precision, fast_dev_run=1, logger=False,
        enable_progress_bar=False, enable_model_summary=False,
    )
    loader = DataLoader(Batches(), batch_size=None)
    trainer.fit(module, train_dataloaders=loader)
    assert trainer.precision == "bf16-mixed"
    assert len(losses) == 1 and torch.isfinite(losses[0])


# ---- loader defaults -----------------------------------------------------------------------


def test_auto_workers() -> None:
    assert auto_workers(cores=16, processes=1) == min(MAX_AUTO_WORKERS, 15) == 12
    assert auto_workers(cores=16, processes=2) == 7
    assert auto_workers(cores=2, processes=1) == 1
    assert auto_workers(cores=1, processes=1) == 0
    assert auto_workers(cores=64, processes=8) == 7


def test_loader_options(tmp_path) -> None:
    root = write_upcount(tmp_path / "u", {"train": {"0001": [[[5.0, 5.0]]] * 4}}, size=(64, 40))
    common = {"batch_size": 2, "frame_size": (64, 40), "mosaic": {"p": 0.0}}
    dm = DotDataModule(
        "upcount", root, (64, 48), (16, 12), num_workers=1, pin_memory=False, prefetch_factor=3,
        **common,
    )
    loader = dm.train_dataloader()
    assert loader.prefetch_factor == 3 and loader.persistent_workers and not loader.pin_memory
    auto = DotDataModule("upcount", root, (64, 48), (16, 12), num_workers="auto", **common)
    assert auto.num_workers == auto_workers()
    for bad in ({"num_workers": "many"}, {"prefetch_factor": 0}, {"pin_memory": "yes"}):
        with pytest.raises(ConfigError, match="data."):
            DotDataModule("upcount", root, (64, 48), (16, 12), **{**common, **bad})
