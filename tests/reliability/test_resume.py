"""Crash and resume: a training killed with SIGKILL in the middle of an epoch, resumed with
``resume=<run dir>``, ends exactly where an uninterrupted run with the same seed ends.

The resumed run starts from ``last.ckpt`` of the last finished epoch. Exactness needs the
data pipeline's randomness to depend on (seed, epoch, sample) only (dotloc.data.seeding), the
first epoch after the restart to know its number before Lightning restores its loops (the data
module's state in the checkpoint) and the global generators to be re-seeded per epoch (drop
path of MiT). The unit tests below check those three pieces one by one.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from dotloc.data.seeding import EpochSampler, SampleRandom, seed_epoch

from .conftest import SYNTHETIC, run, start, train_overrides


def _lines(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()] if path.is_file() else []


def _trained_in_epoch(metrics_csv: Path, epoch: int) -> bool:
    """Whether the CSV logger has a training step of ``epoch`` (read while it is written)."""
    try:
        rows = list(csv.DictReader(metrics_csv.read_text().splitlines()))
    except (OSError, csv.Error):
        return False
    return any(r.get("epoch") == str(epoch) and r.get("train/loss_step") for r in rows)


def test_sigkill_mid_epoch_then_resume_equals_an_uninterrupted_run(
    reliability_data, tmp_path
) -> None:
    def args(run_dir: Path) -> list[str]:
        return [
            *train_overrides(reliability_data, run_dir, epochs=3),
            "+logger.csv.flush_logs_every_n_steps=1",  # so the test sees the steps of epoch 1
            f"hydra.run.dir={run_dir}",
        ]

    whole, killed = tmp_path / "whole", tmp_path / "killed"
    uninterrupted = start("train.py", args(whole), tmp_path / "whole.log")
    victim = start("train.py", args(killed), tmp_path / "killed.log")
    deadline = time.monotonic() + 240
    try:
        while True:
            assert victim.poll() is None, (tmp_path / "killed.log").read_text()[-3000:]
            assert time.monotonic() < deadline, "epoch 1 never started"
            if (
                len(_lines(killed / "epochs.jsonl")) == 1
                and (killed / "checkpoints" / "last.ckpt").is_file()
                and _trained_in_epoch(killed / "csv" / "metrics.csv", 1)
            ):
                os.kill(victim.pid, signal.SIGKILL)
                break
            time.sleep(0.02)
    finally:
        victim.kill()
        victim.wait()
    assert victim.returncode == -signal.SIGKILL
    # killed in epoch 1: its training had started, its validation had not ended
    assert [line["epoch"] for line in _lines(killed / "epochs.jsonl")] == [0]
    assert json.loads((killed / "run.json").read_text())["status"] == "running"
    assert torch.load(killed / "checkpoints" / "last.ckpt", weights_only=True)["epoch"] == 0

    resumed = run("train.py", [f"resume={killed}"])
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    assert uninterrupted.wait(timeout=240) == 0, (tmp_path / "whole.log").read_text()[-3000:]

    record = json.loads((killed / "run.json").read_text())
    assert record["status"] == "finished" and record["resumed"] is True
    # the test metrics of the best checkpoint: identical, no tolerance
    assert json.loads((killed / "metrics.json").read_text()) == json.loads(
        (whole / "metrics.json").read_text()
    )
    # every epoch's validation metrics and last training losses, the resumed epochs 1 and 2 included
    a, b = _lines(whole / "epochs.jsonl"), _lines(killed / "epochs.jsonl")
    assert [line["epoch"] for line in a] == [line["epoch"] for line in b] == [0, 1, 2]
    for line_a, line_b in zip(a, b):
        # (callback_metrics carry the previous epoch's *_epoch means, which a restarted process lacks)
        assert (
            line_a.keys() >= line_b.keys()
            and {"val/lmap", "val/loss", "train/loss_step"} <= line_b.keys()
        )
        assert {k: line_a[k] for k in line_b} == line_b
    # and the final weights and optimiser state, bit for bit
    last_a = torch.load(whole / "checkpoints" / "last.ckpt", weights_only=True)
    last_b = torch.load(killed / "checkpoints" / "last.ckpt", weights_only=True)
    assert last_a["global_step"] == last_b["global_step"] == 12
    assert all(torch.equal(v, last_b["state_dict"][k]) for k, v in last_a["state_dict"].items())
    moments = zip(
        last_a["optimizer_states"][0]["state"].values(),
        last_b["optimizer_states"][0]["state"].values(),
    )
    assert all(torch.equal(x["exp_avg"], y["exp_avg"]) for x, y in moments)


# ---- the pieces -------------------------------------------------------------------------------


@pytest.fixture
def train_module(reliability_data):
    """The training data of :data:`SYNTHETIC` with mosaic and the full augmentation."""
    from dotloc.data.datamodule import DotDataModule

    def make(**options) -> DotDataModule:
        torch.manual_seed(11)  # the run seed (seed_everything in a real run)
        return DotDataModule(
            "synthetic",
            reliability_data / "synthetic",
            (256, 160),
            (64, 40),
            batch_size=2,
            synthetic=SYNTHETIC,
            frame_size=(256, 160),
            **options,
        )

    return make


def test_a_sample_depends_on_seed_epoch_and_index_only(train_module) -> None:
    data = train_module(num_workers=0).build_dataset("train")
    data.set_epoch(1)
    direct = data[2]["image"]
    for i in (0, 3, 1):  # reading other samples first changes nothing
        data[i]
    assert torch.equal(data[2]["image"], direct)
    data.set_epoch(0)
    assert not torch.equal(data[2]["image"], direct)  # another epoch, another augmentation
    other_seed = SampleRandom(salt=2, seed=data.random.seed + 1)
    assert other_seed.generator(2).integers(2**62) != data.random.generator(2).integers(2**62)


def test_persistent_workers_follow_the_epoch_whatever_their_number(train_module) -> None:
    def epochs(workers: int) -> list[list[tuple[list[str], torch.Tensor]]]:
        loader = train_module(num_workers=workers).train_dataloader()
        out = []
        for epoch in range(2):
            loader.sampler.set_epoch(epoch)  # what Lightning does before every epoch
            out.append([(b["stem"], b["image"]) for b in loader])
        return out

    main, workers = epochs(0), epochs(2)
    for epoch in range(2):
        assert [s for s, _ in main[epoch]] == [s for s, _ in workers[epoch]]
        assert all(torch.equal(x, y) for (_, x), (_, y) in zip(main[epoch], workers[epoch]))
    assert not torch.equal(torch.cat([x for _, x in main[0]]), torch.cat([x for _, x in main[1]]))


def test_the_data_module_state_gives_a_resumed_loader_its_epoch(train_module) -> None:
    first = train_module(num_workers=0)
    loader = first.train_dataloader()
    loader.sampler.set_epoch(2)
    epoch_2 = [(b["stem"], b["image"]) for b in loader]

    resumed = train_module(num_workers=0)
    assert resumed.state_dict() == {"train_epoch": 0}
    resumed.load_state_dict({"train_epoch": 2})  # Lightning: before it makes the train loader
    assert resumed.state_dict() == {"train_epoch": 2}
    fresh = [(b["stem"], b["image"]) for b in resumed.train_dataloader()]  # no set_epoch yet
    assert [s for s, _ in fresh] == [s for s, _ in epoch_2]
    assert all(torch.equal(x, y) for (_, x), (_, y) in zip(fresh, epoch_2))


def test_epoch_sampler_is_a_permutation_of_seed_and_epoch() -> None:
    class Ten:
        def __init__(self) -> None:
            self.epochs: list[int] = []

        def __len__(self) -> int:
            return 10

        def set_epoch(self, epoch: int) -> None:
            self.epochs.append(epoch)

    data = Ten()
    sampler = EpochSampler(data, seed=7, epoch=3)
    order = list(sampler)
    assert sorted(order) == list(range(10)) and data.epochs == [3]
    assert list(EpochSampler(list(range(10)), seed=7, epoch=3)) == order
    sampler.set_epoch(4)
    assert data.epochs == [3, 4] and list(sampler) != order


def test_seed_epoch_seeds_every_generator_from_the_global_seed_and_epoch(monkeypatch) -> None:
    monkeypatch.delenv("PL_GLOBAL_SEED", raising=False)
    assert seed_epoch(1) is None
    monkeypatch.setenv("PL_GLOBAL_SEED", "42")
    draws = []
    for epoch in (1, 2, 1):
        seed_epoch(epoch)
        draws.append((torch.rand(1).item(), float(np.random.rand()), __import__("random").random()))
    assert draws[0] == draws[2] and draws[0] != draws[1]
