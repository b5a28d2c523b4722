"""Time the L-AP evaluator at the scale of the UP-COUNT test set.

Builds synthetic data of that scale (31 sequences, 1,687 frames with people, 68,685 GT points,
at most 1,039 in a frame, 3840 x 2160; clustered crowds, about 90 % of heads detected with a
few pixels of noise, 8 % false positives, a few detections on frames without people) and
times ``evaluate_lap`` for the 25 pixel thresholds in both modes, and the toolkit's relative
thresholds. ``--gt-dir`` takes the toolkit's ``<seq>.mat`` ground truth instead of synthetic
points (predictions are still synthesised). ``--files`` also times writing and reading the
``<stem>_loc.txt`` files.

    taskset -c 0 python benchmarks/bench_lap.py [--gt-dir DIR] [--repeat 3] [--files]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np

from dotloc.evaluation import (
    Frame,
    evaluate_lap,
    load_frames,
    read_toolkit_anno,
    write_prediction_dir,
)

WIDTH, HEIGHT = 3840, 2160
N_SEQUENCES, N_FRAMES, N_POINTS, MAX_PER_FRAME = 31, 1687, 68_685, 1039


def frame_counts(rng: np.random.Generator) -> list[np.ndarray]:
    """Per-sequence arrays of per-frame head counts with the test set's totals: one dense
    sequence of 24 frames (about 1,000 heads each, max 1,039) and 30 sparser ones."""
    dense = rng.integers(930, MAX_PER_FRAME, 24)
    dense[0] = MAX_PER_FRAME
    rest_frames = N_FRAMES - len(dense)
    rest_total = N_POINTS - int(dense.sum())
    weights = rng.lognormal(0.0, 1.0, rest_frames)
    counts = np.maximum(1, np.floor(weights / weights.sum() * rest_total)).astype(np.int64)
    counts = np.minimum(counts, 600)
    while counts.sum() != rest_total:  # fix the rounding, one head at a time
        k = rng.integers(rest_frames)
        step = 1 if counts.sum() < rest_total else -1
        if 1 <= counts[k] + step <= 600:
            counts[k] += step
    cuts = np.sort(rng.choice(np.arange(1, rest_frames), N_SEQUENCES - 2, replace=False))
    return [dense, *np.split(counts, cuts)]


def crowd(rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` head points in a few Gaussian clusters, inside the frame."""
    n_clusters = int(rng.integers(1, 6))
    centres = rng.uniform([200, 200], [WIDTH - 200, HEIGHT - 200], (n_clusters, 2))
    spread = rng.uniform(60, 500, n_clusters)
    out = np.zeros((0, 2))
    while len(out) < n:  # redraw the points that fall outside the frame
        which = rng.integers(n_clusters, size=n)
        pts = centres[which] + rng.normal(0, 1, (n, 2)) * spread[which, None]
        inside = (pts >= 0).all(axis=1) & (pts[:, 0] < WIDTH) & (pts[:, 1] < HEIGHT)
        out = np.concatenate([out, pts[inside]])
    return out[:n]


def predictions(rng: np.random.Generator, gt: np.ndarray) -> np.ndarray:
    """Detections of ``gt``: 90 % found with 2.5 px noise, plus 8 % false positives."""
    found = gt[rng.random(len(gt)) < 0.9]
    tp = found + rng.normal(0, 2.5, found.shape)
    fp = rng.uniform([0, 0], [WIDTH, HEIGHT], (int(rng.poisson(0.08 * len(gt) + 0.2)), 2))
    conf = np.concatenate([rng.beta(5, 2, len(tp)), rng.beta(2, 5, len(fp))])
    return np.column_stack([np.concatenate([tp, fp]), conf])


def synthetic_frames(rng: np.random.Generator) -> list[Frame]:
    frames = []
    for s, counts in enumerate(frame_counts(rng)):
        for f, n in enumerate(counts):
            gt = crowd(rng, int(n))
            frames.append(
                Frame(f"{s:04d}", f, gt, predictions(rng, gt), image_size=(WIDTH, HEIGHT))
            )
        # a frame without people, with a stray detection, at the end of each sequence
        stray = [[rng.uniform(0, WIDTH), rng.uniform(0, HEIGHT), 0.3]]
        frames.append(
            Frame(f"{s:04d}", len(counts), np.zeros((0, 2)), stray, image_size=(WIDTH, HEIGHT))
        )
    return frames


def toolkit_frames(rng: np.random.Generator, gt_dir: Path) -> list[Frame]:
    frames = []
    mats = sorted(gt_dir.glob("*.mat"))
    if not mats:
        sys.exit(f"{gt_dir}: no <seq>.mat files")
    for mat in mats:
        gt = read_toolkit_anno(mat)
        for f in range(min(gt), max(gt) + 1):  # frames without people get empty GT
            points = gt.get(f, np.zeros((0, 2)))
            frames.append(
                Frame(mat.stem, f, points, predictions(rng, points), image_size=(WIDTH, HEIGHT))
            )
    return frames


def best_time(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--gt-dir", type=Path, help="toolkit ground truth: a folder of <seq>.mat files"
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3, help="report the best of this many runs")
    parser.add_argument(
        "--files", action="store_true", help="also time writing and reading _loc.txt files"
    )
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    frames = toolkit_frames(rng, args.gt_dir) if args.gt_dir else synthetic_frames(rng)
    built = time.perf_counter() - t0
    with_people = [f for f in frames if len(f.gt)]
    print(
        f"data: {'toolkit GT from ' + str(args.gt_dir) if args.gt_dir else 'synthetic'}; "
        f"{len({f.sequence for f in frames})} sequences, {len(frames)} frames "
        f"({len(with_people)} with people), {sum(len(f.gt) for f in frames)} GT points "
        f"(max {max(len(f.gt) for f in frames)} per frame), {sum(len(f.pred) for f in frames)} "
        f"detections; built in {built:.1f} s"
    )
    for mode in ("toolkit", "strict"):
        seconds, result = best_time(lambda m=mode: evaluate_lap(frames, mode=m), args.repeat)
        print(
            f"evaluate_lap mode={mode:7s} 25 thresholds: {seconds:6.3f} s   L-mAP {result.lmap:.4f}  "
            f"L-AP@10 {result.ap[10]:.4f}"
        )
    seconds, result = best_time(lambda: evaluate_lap(frames, relative=True), args.repeat)
    print(
        f"evaluate_lap mode=toolkit {len(result.thresholds)} relative thresholds: {seconds:6.3f} s   "
        f"mean {result.lmap:.4f}"
    )
    seconds, _ = best_time(lambda: evaluate_lap(frames, per_sequence=True), args.repeat)
    print(f"evaluate_lap mode=toolkit 25 thresholds + per-sequence AP: {seconds:6.3f} s")

    if args.files:
        with tempfile.TemporaryDirectory() as tmp:
            stems = {f"{f.sequence}__{int(f.frame):04d}__60.0": f for f in frames}
            t0 = time.perf_counter()
            write_prediction_dir(tmp, {s: f.pred for s, f in stems.items()})
            written = time.perf_counter() - t0
            t0 = time.perf_counter()
            loaded, _ = load_frames({s: f.gt for s, f in stems.items()}, tmp)
            read = time.perf_counter() - t0
            again = evaluate_lap(loaded)
        print(
            f"files: wrote {len(stems)} _loc.txt in {written:.2f} s, read back in {read:.2f} s; "
            f"L-mAP from files {again.lmap:.4f}"
        )


if __name__ == "__main__":
    main()
