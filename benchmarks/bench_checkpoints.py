"""Parameters and latency per frame of trained checkpoints (for results tables).

For each checkpoint: its parameter count and the median wall time of ``dotloc.predict_points``
on one frame of its training size (or ``--size``), after warm-up runs. Frames are random uint8
images; the network's cost does not depend on them.

    python benchmarks/bench_checkpoints.py logs/train/runs/*/checkpoints/best-*.ckpt --threads 2
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import torch

from dotloc.checkpoint import load_model
from dotloc.inference import predict_points


def measure(path: str, size: tuple[int, int] | None, runs: int, warmup: int, strategy: str, tiles: list[int]) -> dict:
    """Parameters and median ms per frame of one checkpoint."""
    model, hparams = load_model(path)
    width, height = size or tuple(hparams.get("image_size") or (512, 288))
    frame = np.random.default_rng(0).integers(0, 256, (height, width, 3), dtype=np.uint8)
    times = []
    for i in range(warmup + runs):
        start = time.perf_counter()
        predict_points(model, [frame], strategy=strategy, tiles=tiles)
        if i >= warmup:
            times.append((time.perf_counter() - start) * 1000)
    return {
        "checkpoint": path,
        "params": sum(p.numel() for p in model.parameters()),
        "size": [width, height],
        "strategy": strategy,
        "ms_per_frame": statistics.median(times),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoints", nargs="+")
    parser.add_argument("--size", type=int, nargs=2, default=None, metavar=("W", "H"))
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--warmup", type=int, default=3)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--strategy", default="full", choices=("full", "sliding_window"))
    parser.add_argument("--tiles", type=int, nargs=2, default=[4, 4])
    parser.add_argument("--json", default=None, help="also write the rows to this file")
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
    rows = [measure(p, tuple(args.size) if args.size else None, args.runs, args.warmup, args.strategy, args.tiles)
            for p in args.checkpoints]
    print(f"{'params':>12} {'ms/frame':>9}  checkpoint")
    for row in rows:
        print(f"{row['params']:>12,} {row['ms_per_frame']:>9.1f}  {row['checkpoint']}")
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(rows, handle, indent=2)


if __name__ == "__main__":
    main()
