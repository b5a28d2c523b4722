"""GPU check: what the paper's training and inference need of a GPU node, in one run.

Rows (one table, also written as JSON):

1. ``latency_fp16``: Dot + PD MiT-B2 inference on one 3840x2176 frame in fp16 (the paper:
   13 ms on an RTX 4090), median of timed runs after warm-up;
2. ``train_step``: one optimiser step of Dot + PD MiT-B2 with the PDL loss at 3840x2176, batch 4
   and 8, in 16-mixed and bf16-mixed (median ms, peak GPU memory);
3. ``loader``: the default recipe's training loader (``num_workers: auto`` from the machine's
   cores) on 4K JPEGs: samples/s;
4. ``supply_demand``: the loader's samples/s over the samples/s the batch-8 16-mixed step
   consumes (>= 1: the GPU never waits for data);
5. ``fast_dev_run``: ``python src/train.py experiment=upcount_paper`` for one batch on a
   synthetic UP-COUNT tree of 4K frames;
6. ``ddp``: a DDP start (NCCL) on every GPU of the machine: processes join, all-reduce, leave;
7. ``jpeg_decode``: one frame-sized JPEG decoded on the CPU (simplejpeg, else OpenCV) and by
   nvjpeg on the GPU (``jpeg_decoder=nvjpeg`` of predict and eval): median ms of each and the
   largest pixel difference between them.

Without CUDA (``--tiny``, and always on a CPU) it runs the same rows small on the CPU: 256x160
inputs, resnet18 (mit_b0 for the latency row), no pretrained weights, bf16 only, gloo with two
processes; the rows are then marked ``cpu-tiny`` and say nothing of a GPU.

Usage: python benchmarks/gpu_check.py [--out gpu_check.json] [--tiny] [--repeats 10]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]
FULL = {"frame": (3840, 2160), "network": (3840, 2176), "mask": (960, 544), "encoder": "mit_b2",
        "latency_encoder": "mit_b2", "batches": (4, 8), "frames": 16}
TINY = {"frame": (256, 144), "network": (256, 160), "mask": (64, 40), "encoder": "resnet18",
        "latency_encoder": "mit_b0", "batches": (2, 4), "frames": 8}


def timed(run: Callable[[], Any], repeats: int, sync: Callable[[], None]) -> float:
    """Median milliseconds of ``run`` over ``repeats`` calls after two warm-up calls."""
    for _ in range(2):
        run()
    sync()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        sync()
        times.append((time.perf_counter() - start) * 1000)
    return statistics.median(times)


def network(encoder: str, device: torch.device) -> torch.nn.Module:
    """Dot + PD at factor 4, random weights."""
    from dotloc.models import build_model

    return build_model(encoder=encoder, encoder_weights=None, stem="pd", factor=4).to(device)


def latency(sizes: dict, device: torch.device, repeats: int, sync) -> dict:
    model = network(sizes["latency_encoder"], device).eval()
    width, height = sizes["network"]
    dtype = torch.float16 if device.type == "cuda" else torch.bfloat16
    image = torch.randn(1, 3, height, width, device=device)
    with torch.inference_mode(), torch.autocast(device.type, dtype=dtype):
        ms = timed(lambda: model(image), repeats, sync)
    return {"row": "latency_fp16" if device.type == "cuda" else "latency_bf16",
            "encoder": sizes["latency_encoder"], "size": f"{width}x{height}", "ms": round(ms, 2)}


def train_step(sizes: dict, device: torch.device, batch: int, precision: str, repeats: int,
               sync) -> dict:
    """One row: median ms of an AdamW step of Dot + PD with the PDL loss, and peak memory."""
    from dotloc.losses import build_loss
    from dotloc.targets import gaussian_targets

    width, height = sizes["network"]
    row = {"row": "train_step", "batch": batch, "precision": precision, "size": f"{width}x{height}"}
    torch.manual_seed(0)
    model = network(sizes["encoder"], device).train()
    loss_fn = build_loss("pdl", factor=4)
    optimizer = torch.optim.AdamW(model.parameters(), lr=3e-4)
    scaler = torch.amp.GradScaler(enabled=precision == "16-mixed")
    dtype = torch.float16 if precision == "16-mixed" else torch.bfloat16
    images = torch.randn(batch, 3, height, width, device=device)
    rng = np.random.default_rng(0)
    points = [torch.from_numpy(rng.uniform(0, [width - 1, height - 1], (200, 2)).astype(np.float32))
              for _ in range(batch)]
    target = gaussian_targets(points, (width, height), sizes["mask"], device=device)

    def step() -> None:
        optimizer.zero_grad(set_to_none=True)
        with torch.autocast(device.type, dtype=dtype):
            loss = loss_fn(model(images), target, points)["loss"]
        scaler.scale(loss).backward()
        scaler.step(optimizer)
        scaler.update()

    if device.type == "cuda":
        torch.cuda.reset_peak_memory_stats()
    try:
        ms = timed(step, repeats, sync)
    except torch.OutOfMemoryError:
        return {**row, "ms": None, "note": "out of memory"}
    memory = torch.cuda.max_memory_allocated() / 2**30 if device.type == "cuda" else None
    return {**row, "ms": round(ms, 1), "samples_per_s": round(batch * 1000 / ms, 3),
            "peak_gib": None if memory is None else round(memory, 2)}


def train_steps(sizes: dict, device: torch.device, repeats: int, sync) -> list[dict]:
    """Every batch size in 16-mixed and bf16-mixed (bf16 only on a CPU)."""
    precisions = ("16-mixed", "bf16-mixed") if device.type == "cuda" else ("bf16-mixed",)
    rows = []
    for batch in sizes["batches"]:
        for precision in precisions:
            rows.append(train_step(sizes, device, batch, precision, repeats, sync))
            if device.type == "cuda":
                torch.cuda.empty_cache()
    return rows


def write_tree(root: Path, sizes: dict) -> Path:
    """An UP-COUNT tree of textured JPEG frames with points: train, val and test sequences."""
    width, height = sizes["frame"]
    root.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    low = rng.integers(0, 255, (max(2, height // 16), max(2, width // 16), 3), dtype=np.uint8)
    image = cv2.resize(low, (width, height), interpolation=cv2.INTER_CUBIC)
    image = np.clip(image.astype(np.int16) + rng.normal(0, 12, image.shape), 0, 255).astype(np.uint8)
    _, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 92])
    splits = {"train": "0001", "val": "0002", "test": "0003"}
    for split, sequence in splits.items():
        (root / f"{split}.txt").write_text(sequence + "\n")
        count = sizes["frames"] if split == "train" else 1
        for i in range(count):
            stem = f"{sequence}__{i:04d}__60.0"
            image_path = root / "images" / sequence / f"{stem}.jpg"
            image_path.parent.mkdir(parents=True, exist_ok=True)
            image_path.write_bytes(data.tobytes())
            label = root / "labels" / sequence / f"{stem}.txt"
            label.parent.mkdir(parents=True, exist_ok=True)
            xy = rng.uniform(0, [width - 1, height - 1], (100, 2))
            label.write_text("".join(f"{x:.1f} {y:.1f}\n" for x, y in xy))
    return root


def loader_rate(root: Path, sizes: dict, batch: int) -> dict:
    from omegaconf import OmegaConf

    from dotloc.data import DotDataModule

    recipe = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "data" / "upcount.yaml"))
    dm = DotDataModule("upcount", root, sizes["network"], sizes["mask"], batch_size=batch,
                       num_workers="auto", frame_size=sizes["frame"], augment=recipe["augment"],
                       mosaic=recipe["mosaic"], prefetch_factor=recipe["prefetch_factor"])
    loader = dm.train_dataloader()
    iterator = iter(loader)
    next(iterator)  # workers started
    count, start = 0, time.perf_counter()
    for _ in range(2):
        for out in iterator:
            count += int(out["image"].shape[0])
        loader.sampler.set_epoch(1)
        iterator = iter(loader)
    seconds = time.perf_counter() - start
    return {"row": "loader", "workers": dm.num_workers, "cores": os.cpu_count(), "batch": batch,
            "samples_per_s": round(count / seconds, 2)}


def fast_dev_run(root: Path, sizes: dict, run_dir: Path, cuda: bool) -> dict:
    width, height = sizes["network"]
    args = [
        "experiment=upcount_paper", f"data.root={root}", "encoder.weights=null",
        "trainer.fast_dev_run=1", "logger=csv", "callbacks.progress_bar=null",
        f"hydra.run.dir={run_dir}", f"paths.log_dir={run_dir.parent / 'logs'}",
        "data.batch_size=2", "data.num_workers=auto",
    ]
    if cuda:
        args += ["trainer=gpu"]
    else:
        args += [f"encoder={sizes['encoder']}", "trainer=cpu", f"data.image_size=[{width},{height}]",
                 f"data.mask_size=[{sizes['mask'][0]},{sizes['mask'][1]}]",
                 f"data.frame_size=[{sizes['frame'][0]},{sizes['frame'][1]}]"]
    start = time.perf_counter()
    result = subprocess.run([sys.executable, str(ROOT / "src" / "train.py"), *args],
                            capture_output=True, text=True, cwd=ROOT, timeout=600, check=False)
    row = {"row": "fast_dev_run", "experiment": "upcount_paper", "size": f"{width}x{height}",
           "ok": result.returncode == 0, "s": round(time.perf_counter() - start, 1)}
    if result.returncode != 0:
        row["error"] = result.stderr[-1500:]
    return row


def _ddp_worker(rank: int, world: int, backend: str, port: int, out: str) -> None:
    import torch.distributed as dist

    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    device = torch.device("cuda", rank) if backend == "nccl" else torch.device("cpu")
    if backend == "nccl":
        torch.cuda.set_device(rank)
    dist.init_process_group(backend, rank=rank, world_size=world)
    value = torch.tensor([float(rank + 1)], device=device)
    dist.all_reduce(value)
    if rank == 0:
        Path(out).write_text(json.dumps({"sum": float(value.item())}))
    dist.destroy_process_group()


def ddp_start(cuda: bool, tmp: Path) -> dict:
    import socket

    import torch.multiprocessing as mp
    from torch.multiprocessing.spawn import ProcessException

    world = torch.cuda.device_count() if cuda else 2
    backend = "nccl" if cuda else "gloo"
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    out = tmp / "ddp.json"
    here = str(Path(__file__).resolve().parent)
    if here not in sys.path:  # spawned processes import this file by its module name
        sys.path.insert(0, here)
    start = time.perf_counter()
    try:
        mp.spawn(_ddp_worker, args=(world, backend, port, str(out)), nprocs=world, join=True)
        total = json.loads(out.read_text())["sum"]
        ok = total == world * (world + 1) / 2
    except (ProcessException, RuntimeError, OSError, KeyError) as error:  # the row says why
        return {"row": "ddp", "backend": backend, "processes": world, "ok": False,
                "error": str(error)[-500:]}
    return {"row": "ddp", "backend": backend, "processes": world, "ok": ok,
            "s": round(time.perf_counter() - start, 1)}


def jpeg_decode(sizes: dict, cuda: bool, repeats: int) -> dict:
    """CPU and nvjpeg decode of one frame-sized JPEG (nvjpeg only with CUDA)."""
    from dotloc.data.images import _nvjpeg_decode, decode_jpeg, jpeg_decoder

    width, height = sizes["frame"]
    rng = np.random.default_rng(0)
    low = rng.integers(0, 255, (max(1, height // 16), max(1, width // 16), 3), dtype=np.uint8)
    image = cv2.resize(low, (width, height), interpolation=cv2.INTER_CUBIC)
    data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 92])[1].tobytes()
    decoder = jpeg_decoder() if jpeg_decoder() != "nvjpeg" else "simplejpeg"
    cpu = decode_jpeg(data, decoder=decoder)
    cpu_ms = timed(lambda: decode_jpeg(data, decoder=decoder), repeats, lambda: None)
    row: dict[str, Any] = {"row": "jpeg_decode", "size": f"{width}x{height}", "cpu": decoder,
                           "cpu_ms": round(cpu_ms, 2)}
    if not cuda:
        return {**row, "nvjpeg_ms": None, "max_diff": None}
    gpu = _nvjpeg_decode(data)
    if gpu is None:
        return {**row, "nvjpeg_ms": None, "max_diff": None, "error": "nvjpeg did not decode"}
    row["nvjpeg_ms"] = round(timed(lambda: _nvjpeg_decode(data), repeats, torch.cuda.synchronize), 2)
    row["max_diff"] = int(np.abs(gpu.astype(np.int16) - cpu.astype(np.int16)).max())
    return row


def table(rows: list[dict]) -> str:
    """One line per row: its name, then its fields."""
    lines = []
    for row in rows:
        fields = "  ".join(f"{k}={v}" for k, v in row.items() if k not in ("row", "error"))
        lines.append(f"  {row['row']:<14} {fields}")
        if "error" in row:
            lines.append(f"  {'':<14} error: {row['error'].strip().splitlines()[-1][:200]}")
    return "\n".join(lines)


def run(tiny: bool, repeats: int, out: Path) -> dict:
    """Every row; returns the report written to ``out``."""
    cuda = torch.cuda.is_available() and not tiny
    sizes = FULL if cuda else TINY
    device = torch.device("cuda" if cuda else "cpu")
    sync = torch.cuda.synchronize if cuda else (lambda: None)
    if cuda:
        torch.backends.cudnn.benchmark = True
    rows = [latency(sizes, device, repeats, sync), *train_steps(sizes, device, repeats, sync)]
    with tempfile.TemporaryDirectory(prefix="gpu_check_") as tmp:
        tree = write_tree(Path(tmp) / "upcount", sizes)
        batch = max(sizes["batches"])
        rows.append(loader_rate(tree, sizes, batch))
        step = next((r for r in rows if r["row"] == "train_step" and r.get("batch") == batch
                     and r.get("ms")), None)
        if step is not None:
            demand = step["samples_per_s"]
            rows.append({"row": "supply_demand", "precision": step["precision"], "batch": batch,
                         "loader_samples_per_s": rows[-1]["samples_per_s"],
                         "gpu_samples_per_s": demand,
                         "ratio": round(rows[-1]["samples_per_s"] / demand, 3)})
        rows.append(fast_dev_run(tree, sizes, Path(tmp) / "run", cuda))
        rows.append(ddp_start(cuda, Path(tmp)))
    rows.append(jpeg_decode(sizes, cuda, repeats))
    gpu = torch.cuda.get_device_name(0) if cuda else None
    report = {"mode": "gpu" if cuda else "cpu-tiny", "gpu": gpu, "gpus": torch.cuda.device_count(),
              "cpu_cores": os.cpu_count(), "torch": torch.__version__, "rows": rows}
    out.write_text(json.dumps(report, indent=2))
    return report


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("gpu_check.json"), help="JSON report")
    parser.add_argument("--tiny", action="store_true", help="the small CPU version, even on a GPU")
    parser.add_argument("--repeats", type=int, default=10, help="timed runs per row")
    args = parser.parse_args(argv)
    report = run(args.tiny, args.repeats, args.out)
    title = report["gpu"] or "CPU (tiny sizes: nothing here measures a GPU)"
    print(f"GPU check, {report['mode']} on {title}, {report['cpu_cores']} CPU cores:")
    print(table(report["rows"]))
    print(f"written {args.out}")
    return report


if __name__ == "__main__":
    main()
