"""Frame-size robustness of a checkpoint: L-mAP and border point density at other frame sizes.

The test split is scored as it is (native), re-composed (2 x 2 tiles: 1024 x 576 from 512 x 288
frames; 640 x 360 crops of those tiles) and, for a synthetic set, rendered again by the
generator at 1920 x 1080 and 3840 x 2160 (same generator options and people per pixel, another
seed, cached under ``--cache``). Per size it prints L-mAP (toolkit mode, 1..25 px), its difference to the native
size, and the border density ratio of the predictions (points per pixel in an 8 px band along
the edges over points per pixel inside; ``bottom``: the last 8 rows alone) next to the ground
truth's. Each render is also scored cut into tiles of the native size: the same scenes at the
native size, so that row minus the render's shows what the frame size itself costs. The goal: every size within 2 L-mAP of native, border ratio <= 1.5.

    python benchmarks/bench_sizes.py logs/train/runs/<run>/checkpoints/best.ckpt \\
        --root data/synthetic --split test --json sizes.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from dotloc.checkpoint import load_model
from dotloc.data.images import read_image
from dotloc.data.labels import read_points
from dotloc.data.upcount import upcount_records
from dotloc.errors import DotlocError
from dotloc.evaluation.frame_sizes import (
    SizedFrame,
    border_density,
    crop_frames,
    cut_frames,
    tile_frames,
)
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import evaluate_lap
from dotloc.inference.options import extraction_options
from dotloc.inference.predict_points import predict_points

RENDERS = {"fullhd": (1920, 1080), "4k": (3840, 2160)}


def read_split(root: Path, split: str, limit: int | None = None) -> list[SizedFrame]:
    """The frames of one split of an UP-COUNT-layout root, with their label points."""
    records = upcount_records(root, split)[:limit]
    return [SizedFrame(r.stem, read_image(r.image), read_points(r.labels)) for r in records]


def render_set(root: Path, preset: str, cache: Path, split: str, frames: int) -> Path:
    """A synthetic set like ``root``'s (its generator options) rendered at ``preset``."""
    from dotloc.data.synthetic import SyntheticConfig, ensure_synthetic, read_manifest

    params = dict(read_manifest(root)["params"])
    counts = {"n_train_sequences": 0, "n_val_sequences": 0, "n_test_sequences": 0}
    key = {"train": "n_train_sequences", "val": "n_val_sequences"}.get(split, "n_test_sequences")
    counts[key] = max(1, frames // 2)
    # as many people per pixel as in the set's own frames (the tail capped at 5,000 a frame, to
    # keep rendering short), so the frame size is what changes
    area = np.prod(RENDERS[preset]) / np.prod(read_manifest(root)["image_size"])
    params.update(
        counts,
        count_median=float(params["count_median"]) * area,
        max_count=min(5000, int(int(params["max_count"]) * area)),
        preset=preset,
        image_size=None,
        seed=int(params.get("seed", 0)) + 1,
        frames_per_sequence=2,
        eval_frames_per_sequence=2,
    )
    config = SyntheticConfig.from_mapping(params)
    return ensure_synthetic(cache / preset, config, progress=False)


def score(model, frames: list[SizedFrame], options: dict) -> dict:
    """L-mAP, L-AP@5/10 and border densities of ``model`` on ``frames``."""
    preds = []
    start = time.perf_counter()
    for frame in frames:
        preds.append(predict_points(model, [frame.image], **options)[0])
    seconds = time.perf_counter() - start
    lap = evaluate_lap(
        Frame(i, 0, f.points, p, f.size, f.name) for i, (f, p) in enumerate(zip(frames, preds))
    )
    sizes = [f.size for f in frames]
    return {
        "size": list(frames[0].size),
        "frames": len(frames),
        "gt": int(sum(len(f.points) for f in frames)),
        "pred": int(sum(len(p) for p in preds)),
        "lmap": float(lap.lmap),
        "lap5": float(lap.ap_at(5)),
        "lap10": float(lap.ap_at(10)),
        "border": asdict(border_density(preds, sizes)),
        "gt_border": asdict(border_density([f.points for f in frames], sizes)),
        "seconds_per_frame": seconds / len(frames),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("ckpt", type=Path, help="a dotloc checkpoint")
    parser.add_argument("--root", type=Path, default=Path("data/synthetic"))
    parser.add_argument("--split", default="test")
    parser.add_argument("--renders", default="fullhd,4k", help="comma list of fullhd, 4k or ''")
    parser.add_argument("--render-frames", type=int, default=8, help="frames per render size")
    parser.add_argument("--cache", type=Path, default=None, help="default: <root>_sizes")
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--json", type=Path, default=None, help="write the figures here")
    args = parser.parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    try:
        model, hparams = load_model(args.ckpt)
        options = extraction_options(hparams)
        native = read_split(args.root, args.split)
        tiles = tile_frames(native, (2, 2))
        variants = {
            "native": native,
            "tiles 2x2": tiles,
            "crop 640x360": crop_frames(tiles, (640, 360)),
        }
        cache = args.cache or args.root.with_name(args.root.name + "_sizes")
        for preset in filter(None, args.renders.split(",")):
            if preset not in RENDERS:
                raise DotlocError(f"--renders: unknown size {preset!r}; choose from {list(RENDERS)}")
            w, h = RENDERS[preset]
            root = render_set(args.root, preset, cache, args.split, args.render_frames)
            rendered = read_split(root, args.split, args.render_frames)
            variants[f"render {w}x{h}"] = rendered
            # the same frames cut to the native size: what the content costs, not the size
            nw, nh = native[0].size
            variants[f"{w}x{h} cut {nw}x{nh}"] = cut_frames(rendered, (nw, nh))
    except DotlocError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    results = {}
    with torch.inference_mode():
        for name, frames in variants.items():
            results[name] = score(model, frames, options)
    base = results["native"]["lmap"]
    print(f"{args.ckpt} on {args.root} ({args.split}), extraction {options}")
    print(f"{'frames':<22}{'size':>11}{'n':>4}{'GT':>6}{'pred':>6}{'L-mAP':>7}{'d':>6}"
          f"{'border':>8}{'bottom':>8}{'GT bord':>8}{'s/frame':>8}")
    for name, r in results.items():
        print(
            f"{name:<22}{r['size'][0]:>6}x{r['size'][1]:<4}{r['frames']:>4}{r['gt']:>6}{r['pred']:>6}"
            f"{r['lmap']:>7.1f}{r['lmap'] - base:>+6.1f}{r['border']['all']:>8.2f}"
            f"{r['border']['bottom']:>8.2f}{r['gt_border']['all']:>8.2f}{r['seconds_per_frame']:>8.2f}"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
