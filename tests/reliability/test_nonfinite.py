"""A non-finite loss stops training naming the batch's images, or (nonfinite=skip) is skipped
and counted: ``train/skipped_batches`` in the logs and a message at every epoch end."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from dotloc.errors import NonFiniteLossError
from dotloc.training.module import DotModule
from dotloc.training.train_task import train

from .conftest import compose_train, train_overrides


def _train_stems(data_dir: Path) -> list[str]:
    root = data_dir / "synthetic"
    return sorted(
        p.stem
        for s in (root / "train.txt").read_text().split()
        for p in (root / "labels" / s).glob("*.txt")
    )


@pytest.fixture
def nan_loss_on(monkeypatch):
    """Make the training loss NaN on every batch that holds the image ``stem``."""

    def poison(stem: str) -> None:
        original = DotModule.compute_loss

        def compute_loss(self, batch):
            losses, outputs = original(self, batch)
            if self.training and stem in batch["stem"]:
                losses = {**losses, "loss": losses["loss"] * float("nan")}
            return losses, outputs

        monkeypatch.setattr(DotModule, "compute_loss", compute_loss)

    return poison


def test_nan_loss_stops_naming_the_images_of_the_batch(
    reliability_data, tmp_path, nan_loss_on, one_thread
) -> None:
    stem = _train_stems(reliability_data)[2]
    nan_loss_on(stem)
    run_dir = tmp_path / "run"
    cfg = compose_train(
        [*train_overrides(reliability_data, run_dir, epochs=1), "data.batch_size=2"], run_dir
    )
    with pytest.raises(NonFiniteLossError) as info:
        train(cfg)
    message = str(info.value)
    assert "Non-finite loss (nan) at epoch 0" in message and stem in message
    assert "nonfinite=skip" in message and "lower optimizer.lr" in message
    assert message.count("__") == 4  # both images of the batch: <seq>__<frame>__<altitude>, twice
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "failed" and stem in record["error"]


def test_nonfinite_skip_skips_counts_and_finishes(
    reliability_data, tmp_path, nan_loss_on, one_thread, capsys
) -> None:
    nan_loss_on(_train_stems(reliability_data)[0])
    run_dir = tmp_path / "run"
    cfg = compose_train(
        [*train_overrides(reliability_data, run_dir, epochs=2), "nonfinite=skip"], run_dir
    )
    metrics = train(cfg)
    assert metrics["n_images"] == 3  # trained, then tested
    epochs = [json.loads(line) for line in (run_dir / "epochs.jsonl").read_text().splitlines()]
    assert [e["train/skipped_batches"] for e in epochs] == [1.0, 2.0]  # one per epoch, counted on
    out = capsys.readouterr().out
    assert "Skipped 1 batches with a non-finite loss so far." in out
    assert "Skipped 2 batches with a non-finite loss so far." in out
    last = torch.load(run_dir / "checkpoints" / "last.ckpt", weights_only=True)
    # 4 batches per epoch; the poisoned one left the weights alone (AdamW's own step count)
    steps = {float(state["step"]) for state in last["optimizer_states"][0]["state"].values()}
    assert last["global_step"] == 8 and steps == {2 * (4 - 1)}
    assert all(
        torch.isfinite(v).all() for v in last["state_dict"].values() if v.is_floating_point()
    )
    assert json.loads((run_dir / "run.json").read_text())["status"] == "finished"
