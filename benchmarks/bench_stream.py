"""Does rendering fresh synthetic frames keep up with training? Frames/s per worker vs the step.

In one process with one OpenCV / torch thread (what a DataLoader worker has), for the options of
``conf/data/synthetic_stream.yaml``:

1. the stream alone: training samples (rendered, through the set's JPEG quality, mosaic and the
   CPU augmentation of the training pipeline) per second, in the order the training loader asks
   for them (:class:`~dotloc.data.stream.StreamSampler`, so a worker builds each
   sequence's world once), and the same pipeline reading the fixed set's files;
2. the training step of ``--experiment`` (forward, loss, backward, optimiser step on batches
   of the stream) with ``--threads`` torch threads: samples per second it consumes;
3. the verdict, last: ``stream samples/s per worker: <r> vs training step demand: <d> samples/s
   (<workers needed> workers keep it fed)``.

Usage: python benchmarks/bench_stream.py [--batches 16] [--steps 8] [--threads 2]
       [--experiment synthetic_reference] [--data-dir data]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import cv2
import torch
from hydra import compose, initialize_config_dir
from hydra.utils import instantiate
from omegaconf import open_dict

from dotloc.machine import cpu_name
from dotloc.training.config import resolve_train_config

CONF = Path(__file__).resolve().parents[1] / "conf"




def compose_experiment(experiment: str, data_dir: Path, data: str | None = None):
    """The experiment's training config with its data under ``data_dir``."""
    overrides = [f"experiment={experiment}", f"paths.data_dir={data_dir}", "data.num_workers=0"]
    if data:
        overrides.append(f"data={data}")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    with open_dict(cfg):
        cfg.paths.output_dir = str(data_dir / "run")
    return resolve_train_config(cfg)


def samples_per_second(module, batches: int) -> float:
    """Training samples/s of the module's training pipeline in this process, in loader order."""
    loader = module.train_dataloader()
    dataset, order = loader.dataset, list(loader.sampler)
    size = module.batch_size
    wanted = order[: batches * size]
    start = time.perf_counter()
    for i in wanted:
        dataset[i]
    return len(wanted) / (time.perf_counter() - start)


def step_demand(cfg, module, steps: int) -> float:
    """Samples/s the experiment's training step consumes (forward, loss, backward, step)."""
    from dotloc.training.train_task import build_module

    task = build_module(cfg, module)
    optimizer = torch.optim.AdamW(task.parameters(), lr=1e-4)
    loader = module.train_dataloader()
    batches = []
    for batch in loader:
        batches.append(module.on_after_batch_transfer(batch, 0))
        if len(batches) == steps + 1:
            break
    task.train()
    times = []
    for k, batch in enumerate(batches):
        start = time.perf_counter()
        loss = task.compute_loss(batch)[0]["loss"]
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if k:  # the first step warms up
            times.append(time.perf_counter() - start)
    return module.batch_size / (sum(times) / len(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--batches", type=int, default=16, help="batches rendered per figure")
    parser.add_argument("--steps", type=int, default=8, help="training steps timed")
    parser.add_argument("--threads", type=int, default=2, help="torch threads of the step")
    parser.add_argument("--experiment", default="synthetic_reference")
    parser.add_argument(
        "--data-dir", type=Path, default=None,
        help="a data folder whose synthetic/ set to reuse (default: a new one, ~1 min to make)",
    )
    args = parser.parse_args()
    os.environ.setdefault("PL_GLOBAL_SEED", "42")
    torch.manual_seed(42)
    print(f"CPU: {cpu_name()}, {os.cpu_count()} cores; torch {torch.__version__}")
    with tempfile.TemporaryDirectory() as tmp:
        data_dir = args.data_dir or Path(tmp)
        cfg = compose_experiment(args.experiment, data_dir)
        module = instantiate(cfg.data)
        module.setup("fit")  # generates the fixed set (validation and test files)
        files = instantiate(compose_experiment(args.experiment, data_dir, "synthetic").data)
        files.setup("fit")
        cv2.setNumThreads(1)
        torch.set_num_threads(1)
        stream_rate = samples_per_second(module, args.batches)
        files_rate = samples_per_second(files, args.batches)
        print(f"stream, 1 thread: {stream_rate:.1f} samples/s per worker "
              f"({1000 / stream_rate:.0f} ms a sample)")
        print(f"fixed files, 1 thread: {files_rate:.1f} samples/s per worker "
              f"({1000 / files_rate:.0f} ms a sample)")
        torch.set_num_threads(args.threads)
        demand = step_demand(cfg, module, args.steps)
        threads = f"{args.threads} thread{'s' if args.threads > 1 else ''}"
        print(f"training step, {threads}: {demand:.1f} samples/s "
              f"({1000 * module.batch_size / demand:.0f} ms a batch of {module.batch_size})")
        workers = math.ceil(demand / stream_rate)
        print(
            f"stream samples/s per worker: {stream_rate:.1f} vs training step demand: "
            f"{demand:.1f} samples/s ({workers} worker{'s' if workers > 1 else ''} keep it fed)"
        )


if __name__ == "__main__":
    main()
