"""Latency per 3840 x 2160 frame: Dot + PD, Dot (interpolate) and Dot + SW 4 x 4, one encoder.

Each row times ``dotloc.predict_points`` end to end on one uint8 RGB frame (normalisation,
network, peak extraction, points back in frame pixels): the median of ``--runs`` runs after
``--warmup`` runs. The rows take turns, round after round, so that a change in the machine's
load falls on all of them; the process's CPU time per frame is reported beside the wall time,
as it is less sensitive to other work on a shared machine. Weights are random (the network's cost does not depend on them); the main head's bias is
lowered (``--head-bias``) so that point extraction is not swamped by the flat random scores.

- ``pd``: stem Pixel Distill, factor f (default 4), whole frame (the encoder sees 960 x 544).
- ``interpolate``: bilinear 1/f stem, whole frame.
- ``sw``: a ``none``-stem model (f = 1) over N x M tiles fed at native resolution (16 tiles of
  960 x 540 for 4K), so the encoder sees every tile at full resolution, as in the paper.

With ``--onnx`` every row is also exported (fixed input size, dynamic batch) and run with
onnxruntime through the same ``predict_points``; the max |logits| difference to PyTorch on the
benchmark frame is printed. ``--device cuda --half`` runs the PyTorch rows on a GPU with fp16
autocast (the paper: Dot + PD with MiT-B2 at 4K, 13 ms on an RTX 4090).

    python benchmarks/bench_inference.py --encoder resnet18 --runs 3 --onnx
    python benchmarks/bench_inference.py --encoder mit_b2 --device cuda --half --runs 50
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

import dotloc
from dotloc.inference import OnnxDotModel, export_onnx, predict_points, tile_grid
from dotloc.machine import cpu_name

ROWS = {
    "pd": ("Dot + PD", "pd", "full"),
    "interpolate": ("Dot (interpolate)", "interpolate", "full"),
    "sw": ("Dot + SW", "none", "sliding_window"),
}
PAPER_MS = {"pd": 13.0}  # RTX 4090, MiT-B2, 4K (the paper's last paragraph of results)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--encoder", default="resnet18", help="SMP encoder for every row (mit_b2 in the paper)"
    )
    p.add_argument("--width", type=int, default=3840)
    p.add_argument("--height", type=int, default=2160)
    p.add_argument(
        "--factor", type=int, default=4, help="stem reduction of the pd and interpolate rows"
    )
    p.add_argument("--tiles", type=int, nargs=2, default=(4, 4), metavar=("COLS", "ROWS"))
    p.add_argument(
        "--overlap", type=float, default=0, help="sliding-window overlap (pixels or fraction)"
    )
    p.add_argument("--rows", nargs="+", choices=sorted(ROWS), default=["pd", "interpolate", "sw"])
    p.add_argument("--runs", type=int, default=3, help="timed runs per row (median reported)")
    p.add_argument("--warmup", type=int, default=1)
    p.add_argument("--threads", type=int, default=None, help="torch / onnxruntime intra-op threads")
    p.add_argument("--batch-size", type=int, default=1, help="tiles run together in the sw row")
    p.add_argument("--threshold", type=float, default=0.2)
    p.add_argument(
        "--head-bias",
        type=float,
        default=-20.0,
        help="added to the main head's bias: random weights give flat scores near 0.5, so that "
        "nearly every cell would be a point; -20 keeps them below the threshold, like a trained "
        "model on a frame with few people (0 leaves the weights as initialised)",
    )
    p.add_argument("--device", default="cpu", help="cpu or cuda")
    p.add_argument("--half", action="store_true", help="fp16 autocast (CUDA only)")
    p.add_argument("--onnx", action="store_true", help="also time onnxruntime (CPU)")
    p.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = p.parse_args(argv)
    if args.half and not args.device.startswith("cuda"):
        p.error("--half needs --device cuda")
    if args.device.startswith("cuda") and not torch.cuda.is_available():
        p.error("--device cuda: no CUDA device is available here")
    return args




def sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


class Case:
    """One row and backend: a model (eager or onnxruntime) and its ``predict_points`` options."""

    def __init__(self, row: dict, backend: str, model, options: dict, device: torch.device):
        self.row, self.backend, self.model = row, backend, model
        self.options, self.device = options, device
        self.wall: list[float] = []
        self.cpu: list[float] = []
        self.points = 0

    def __call__(self) -> None:
        """One timed frame: wall ms and process CPU s (all threads) appended."""
        sync(self.device)
        wall, cpu = time.perf_counter(), time.process_time()
        points = predict_points(self.model, [self.frame], **self.options)
        sync(self.device)
        self.wall.append((time.perf_counter() - wall) * 1000)
        self.cpu.append(time.process_time() - cpu)
        self.points = len(points[0])


def model_input(frame: np.ndarray, model: torch.nn.Module, tile) -> torch.Tensor:
    """The normalised network input of ``tile`` of ``frame`` (for the parity check)."""
    x = torch.from_numpy(frame[tile.y0 : tile.y1, tile.x0 : tile.x1]).permute(2, 0, 1)[None]
    return model.normalize(x.to(next(model.parameters()).device)).contiguous()


def prepare(key: str, args: argparse.Namespace, frame: np.ndarray, workdir: Path) -> list[Case]:
    """The cases of one row: eager, and onnxruntime with ``--onnx`` (exported here)."""
    name, stem, strategy = ROWS[key]
    device = torch.device(args.device)
    factor = 1 if stem == "none" else args.factor
    model = dotloc.build_model(args.encoder, stem=stem, factor=factor).eval()
    with torch.no_grad():
        model.segmentation_head[0][0].bias += args.head_bias
    options = {
        "strategy": strategy,
        "tiles": tuple(args.tiles),
        "overlap": args.overlap,
        "threshold": args.threshold,
        "batch_size": args.batch_size,
    }
    if strategy == "full":
        tiles = tile_grid(args.width, args.height, 1)
    else:
        tiles = tile_grid(args.width, args.height, tuple(args.tiles), args.overlap, align=factor)
    tile = tiles[0]
    row = {
        "row": name if strategy == "full" else f"{name} {args.tiles[0]}x{args.tiles[1]}",
        "stem": stem,
        "factor": factor,
        "inputs": len(tiles),
        "input_size": f"{tile.width}x{tile.height}",
    }
    cases = []
    if args.onnx:
        path = workdir / f"{key}.onnx"
        export_onnx(model, path, height=tile.height, width=tile.width, check=False)
        runtime = OnnxDotModel(path, threads=args.threads)
        x = model_input(frame, model, tile)
        with torch.inference_mode():
            eager_logits = model(x)[0].numpy()
        row["onnx_max_abs_diff"] = float(np.abs(runtime(x.numpy()) - eager_logits).max())
        cases.append(Case(row, "onnxruntime", runtime, options, torch.device("cpu")))
    model = model.to(device)
    cases.insert(0, Case(row, "eager", model, {**options, "half": args.half}, device))
    for case in cases:
        case.frame = frame
    return cases


def measure(cases: list[Case], runs: int, warmup: int) -> None:
    """Warm every case up, then time them in turn, ``runs`` rounds, so that a change in the
    machine's load during the benchmark falls on every row alike."""
    for case in cases:
        for _ in range(warmup):
            case()
        case.wall.clear()
        case.cpu.clear()
    for round_ in range(runs):
        for case in cases:
            case()
        summary = ", ".join(f"{c.row['row']} {c.backend} {c.wall[-1]:.0f}" for c in cases)
        print(f"  round {round_ + 1}/{runs} (ms): {summary}", flush=True)
    for case in cases:
        prefix = "eager" if case.backend == "eager" else "onnx"
        case.row[f"{prefix}_ms"] = statistics.median(case.wall)
        case.row[f"{prefix}_times_ms"] = case.wall
        case.row[f"{prefix}_cpu_s"] = statistics.median(case.cpu)
        case.row["points"] = case.points


def table(rows: list[dict], args: argparse.Namespace) -> str:
    """The results as a markdown table, with the sliding window / PD ratios."""
    onnx = any("onnx_ms" in r for r in rows)
    head = "| row | stem (f) | model inputs per frame | eager ms/frame | eager CPU s/frame |"
    head += " onnxruntime ms/frame |" if onnx else ""
    head += " points |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        cells = [
            r["row"],
            f"{r['stem']} ({r['factor']})",
            f"{r['inputs']} x {r['input_size']}",
            f"{r['eager_ms']:.1f}",
            f"{r['eager_cpu_s']:.2f}",
        ]
        if onnx:
            cells.append(f"{r['onnx_ms']:.1f}" if "onnx_ms" in r else "-")
        cells.append(str(r["points"]))
        lines.append("| " + " | ".join(cells) + " |")
    by_stem = {r["stem"]: r for r in rows}
    if "pd" in by_stem and "none" in by_stem:
        pd, sw = by_stem["pd"], by_stem["none"]
        ratio = (
            f"sliding window / PD: {sw['eager_ms'] / pd['eager_ms']:.1f}x eager wall time, "
            f"{sw['eager_cpu_s'] / pd['eager_cpu_s']:.1f}x eager CPU time"
        )
        if "onnx_ms" in pd and "onnx_ms" in sw:
            ratio += f", {sw['onnx_ms'] / pd['onnx_ms']:.1f}x onnxruntime wall time"
        lines += ["", ratio]
    if onnx:
        diffs = ", ".join(f"{r['row']} {r['onnx_max_abs_diff']:.1e}" for r in rows)
        lines.append(f"max |onnxruntime - eager| logits on the frame: {diffs}")
    if args.device.startswith("cuda") and "pd" in by_stem:
        lines.append(f"paper: Dot + PD (MiT-B2, 4K) {PAPER_MS['pd']:.0f} ms on an RTX 4090")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> list[dict]:
    """Run the benchmark, print the table, and return its rows."""
    args = parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    if args.device.startswith("cuda"):
        torch.backends.cudnn.benchmark = True
    device_name = (
        torch.cuda.get_device_name(args.device) if args.device.startswith("cuda") else cpu_name()
    )
    command = ["python", "benchmarks/bench_inference.py", *(sys.argv[1:] if argv is None else argv)]
    print(f"command: {' '.join(command)}")
    print(
        f"machine: {device_name}; torch {torch.__version__}, {torch.get_num_threads()} threads"
        + (f"; onnxruntime {__import__('onnxruntime').__version__}" if args.onnx else "")
    )
    print(
        f"frame {args.width}x{args.height}, encoder {args.encoder}, median of {args.runs} after {args.warmup} warm-up",
        flush=True,
    )
    frame = np.random.default_rng(0).integers(0, 256, (args.height, args.width, 3), dtype=np.uint8)
    with tempfile.TemporaryDirectory() as tmp:
        cases = [case for key in args.rows for case in prepare(key, args, frame, Path(tmp))]
        measure(cases, args.runs, args.warmup)
    rows = list({id(c.row): c.row for c in cases}.values())
    print()
    print(table(rows, args))
    if args.json:
        meta = {
            "command": command,
            "machine": device_name,
            "torch": torch.__version__,
            "threads": torch.get_num_threads(),
        }
        args.json.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    return rows


if __name__ == "__main__":
    main()
