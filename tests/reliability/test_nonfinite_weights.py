"""Non-finite weights are caught: a diverged checkpoint is refused on load (naming the tensor)
unless ``allow_nonfinite=true``, export's ONNX check fails on NaN outputs, and a training whose
weights turn NaN stops before any checkpoint holds them, keeping the last good one."""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest
import torch
from PIL import Image

from dotloc.checkpoint import allowing_nonfinite, load_model, save_model_checkpoint
from dotloc.errors import CheckpointError, DotlocError, NonFiniteLossError
from dotloc.training.module import DotModule
from dotloc.training.nonfinite import NonFiniteGuard, first_nonfinite
from dotloc.training.train_task import train
from tests.conftest import NORMALIZATION, spread_dot_model

from .conftest import compose_train, run, train_overrides


@pytest.fixture(scope="module")
def diverged(tmp_path_factory):
    """A checkpoint whose stem's first weight holds 3 NaN and 1 inf value; the model too."""
    model = spread_dot_model()
    name, param = next(iter(model.named_parameters()))
    with torch.no_grad():
        param.view(-1)[:3] = float("nan")
        param.view(-1)[3] = float("inf")
    path = tmp_path_factory.mktemp("diverged") / "diverged.ckpt"
    save_model_checkpoint(path, model, NORMALIZATION)
    return path, name, model


def test_a_checkpoint_with_nan_weights_is_refused_naming_the_tensor(diverged, caplog) -> None:
    path, name, _ = diverged
    with pytest.raises(CheckpointError) as info:
        load_model(path)
    message = str(info.value)
    assert f"tensor 'network.{name}' holds 3 NaN and 1 infinite value(s)" in message
    assert str(path) in message and "allow_nonfinite=true" in message
    with caplog.at_level(logging.WARNING):
        model, _ = load_model(path, allow_nonfinite=True)
    assert "allow_nonfinite=true: loading it anyway" in caplog.text
    assert torch.isnan(dict(model.named_parameters())[name]).sum() == 3
    with allowing_nonfinite():  # what a program's allow_nonfinite=true sets for its task
        load_model(path)
    with pytest.raises(CheckpointError):  # and only within the block
        load_model(path)


def test_buffers_count_too(tmp_path) -> None:
    model = spread_dot_model()
    name, buffer = next((n, b) for n, b in model.named_buffers() if n.endswith("running_var"))
    buffer.fill_(float("nan"))
    path = tmp_path / "nan_buffer.ckpt"
    save_model_checkpoint(path, model, NORMALIZATION)
    with pytest.raises(CheckpointError, match=rf"tensor 'network.{name}' holds {buffer.numel()} NaN"):
        load_model(path)


def test_predict_refuses_a_diverged_checkpoint_with_status_2(diverged, tmp_path) -> None:
    path, name, _ = diverged
    image = tmp_path / "a.png"
    Image.fromarray(np.zeros((64, 96, 3), np.uint8)).save(image)
    refused = run("predict.py", [f"ckpt={path}", f"input={image}", f"out={tmp_path / 'out'}"])
    assert refused.returncode == 2, refused.stderr[-2000:]
    assert f"error: {path}: tensor 'network.{name}' holds 3 NaN" in refused.stderr
    assert "Traceback" not in refused.stderr and not (tmp_path / "out" / "loc").exists()
    allowed = run(
        "predict.py",
        [f"ckpt={path}", f"input={image}", f"out={tmp_path / 'out2'}", "allow_nonfinite=true",
         "progress=false", "outputs.overlays=false"],
    )
    assert allowed.returncode == 0, allowed.stderr[-2000:]
    assert "allow_nonfinite=true: loading it anyway" in allowed.stdout + allowed.stderr


def test_the_onnx_check_fails_on_nan_outputs(diverged, tmp_path) -> None:
    pytest.importorskip("onnxruntime")
    from dotloc.inference.onnx_export import export_onnx

    _, _, model = diverged
    out = tmp_path / "diverged.onnx"
    with pytest.raises(DotlocError, match=r"outputs on a batch of two are not finite"):
        export_onnx(model.eval(), out, height=64, width=64, opset=17)
    assert not out.exists()


def test_first_nonfinite_names_the_first_bad_float_tensor() -> None:
    tensors = [
        ("a", torch.ones(3)),
        ("steps", torch.tensor([7])),
        ("b", torch.tensor([1.0, float("inf")])),
        ("c", torch.tensor([float("nan")])),
    ]
    assert first_nonfinite(tensors) == "b"
    assert first_nonfinite(tensors[:2]) is None


def test_weights_turning_nan_stop_training_and_keep_the_last_good_checkpoint(
    reliability_data, tmp_path, monkeypatch, one_thread
) -> None:
    """The weights turn NaN in the last step of epoch 1 (the loss of that step was finite):
    saving epoch 1's checkpoint is refused, last.ckpt stays epoch 0's."""
    original = DotModule.on_train_batch_end

    def poison(self, outputs, batch, batch_idx):
        original(self, outputs, batch, batch_idx)
        if self.current_epoch == 1 and self.trainer.is_last_batch:
            with torch.no_grad():
                next(self.parameters()).fill_(float("nan"))

    monkeypatch.setattr(DotModule, "on_train_batch_end", poison)
    run_dir = tmp_path / "run"
    cfg = compose_train(train_overrides(reliability_data, run_dir, epochs=3), run_dir)
    with pytest.raises(NonFiniteLossError) as info:
        train(cfg)
    message = str(info.value)
    assert "The weights turned non-finite" in message and "at epoch 1, step 8" in message
    assert "while saving a checkpoint (not written)" in message and "last.ckpt" in message
    last = torch.load(run_dir / "checkpoints" / "last.ckpt", weights_only=True)
    assert last["epoch"] == 0 and last["global_step"] == 4
    assert first_nonfinite(last["state_dict"].items()) is None
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "failed" and "NonFiniteLossError" in record["error"]


def test_restoring_a_lightning_checkpoint_with_nan_weights_is_refused() -> None:
    class Trainer:
        ckpt_path = "run/checkpoints/last.ckpt"

    checkpoint = {"state_dict": {"network.w": torch.tensor([1.0, float("nan")])}}
    with pytest.raises(CheckpointError, match=r"run/checkpoints/last.ckpt: tensor 'network.w'"):
        NonFiniteGuard().on_load_checkpoint(Trainer(), None, checkpoint)
