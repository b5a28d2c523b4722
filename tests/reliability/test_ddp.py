"""DDP on two CPU processes (gloo): trains, validates and tests, with the metrics of one process.

Lightning's ``ddp`` strategy starts the second rank by running src/train.py again (with the
same Hydra run directory). The validation and test splits hold 3 frames, so the
DistributedSampler repeats one on the second rank; the metric keeps one copy per dataset index
and computes from the gathered states, never per rank. Training itself differs between one and
two processes (other batches per step), so the comparison is on the same checkpoint: the DDP
run's own validation and test numbers against src/eval.py on one process.
"""

from __future__ import annotations

import json
from pathlib import Path

from .conftest import N_TEST, N_VAL, run, train_overrides


def _gt_points(data_dir: Path, split: str) -> int:
    root = data_dir / "synthetic"
    sequences = root.joinpath(f"{split}.txt").read_text().split()
    return sum(
        len(p.read_text().splitlines())
        for s in sequences
        for p in (root / "labels" / s).glob("*.txt")
    )


def test_ddp_two_cpu_processes_validate_and_test_like_one(tmp_path, one_thread) -> None:
    data_dir = tmp_path / "data"  # empty: rank 0 generates the set before rank 1 starts
    run_dir = tmp_path / "ddp"
    result = run(
        "train.py",
        [
            *train_overrides(data_dir, run_dir, epochs=2),
            "trainer=ddp",
            "trainer.devices=2",
            f"hydra.run.dir={run_dir}",
        ],
    )
    assert result.returncode == 0, result.stderr[-4000:]
    # both ranks in the one run directory; no second Hydra run directory
    assert "GLOBAL_RANK: 1, MEMBER: 2/2" in (run_dir / "train_ddp_process_1.log").read_text()
    assert not (tmp_path / "logs").exists()

    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "finished" and record["epochs"] == 2
    epochs = [json.loads(line) for line in (run_dir / "epochs.jsonl").read_text().splitlines()]
    assert [e["epoch"] for e in epochs] == [0, 1]  # written by rank 0 only
    assert [e["step"] for e in epochs] == [2, 4]  # each rank trains on half of the 4 frames
    assert all(
        e["val/n_images"] == N_VAL and e["val/n_gt"] == _gt_points(data_dir, "val") for e in epochs
    )
    test = json.loads((run_dir / "metrics.json").read_text())
    assert test["n_images"] == N_TEST and test["n_gt"] == _gt_points(data_dir, "test")

    # one process, the same checkpoint, the same code path (DotModule's validation and test steps)
    import lightning as L
    from hydra.utils import instantiate
    from omegaconf import OmegaConf

    from dotloc.training.records import metrics_document
    from dotloc.training.train_task import build_module

    cfg = OmegaConf.load(run_dir / "config.yaml")
    datamodule = instantiate(cfg.data, _convert_="all")
    module = build_module(cfg, datamodule)
    trainer = L.Trainer(
        accelerator="cpu",
        devices=1,
        logger=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        enable_checkpointing=False,
    )
    best = record["best_ckpt"]
    trainer.test(module, datamodule=datamodule, ckpt_path=best, weights_only=True, verbose=False)
    in_style = {k: v for k, v in test.items() if k != "test_held_out"}  # the first test's keys
    assert metrics_document(module.test_results, "toolkit") == in_style  # equal, no tolerance
    trainer.validate(
        module, datamodule=datamodule, ckpt_path=best, weights_only=True, verbose=False
    )
    validated = {
        k: float(v)
        for k, v in trainer.callback_metrics.items()
        if k.startswith("val/") and k != "val/loss"
    }
    logged = epochs[record["best_epoch"]]  # the DDP validation of the epoch that checkpoint ends
    assert validated == {k: logged[k] for k in validated} and len(validated) == 14
