"""Time the L-mAP bootstrap interval against one evaluation, at the UP-COUNT test set's scale.

The frames are bench_lap.py's synthetic test-set-sized data (31 sequences, 1,687 frames with
people, 68,685 GT points). Prints the time of one ``evaluate_lap`` (25 thresholds), of
``lmap_interval`` with ``--n-boot`` replicates (sequences resampled), and their ratio.

    taskset -c 0 python benchmarks/bench_bootstrap.py [--n-boot 1000]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lap import synthetic_frames  # the same data as the L-AP benchmark

from dotloc.evaluation.bootstrap import lmap_interval
from dotloc.evaluation.lap import evaluate_lap


def main() -> None:
    """Build the frames, time both, print the figures."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n-boot", type=int, default=1000)
    args = parser.parse_args()
    frames = synthetic_frames(np.random.default_rng(0))
    t0 = time.perf_counter()
    lap = evaluate_lap(frames)
    t_eval = time.perf_counter() - t0
    t0 = time.perf_counter()
    ci = lmap_interval(frames, n_boot=args.n_boot)
    t_boot = time.perf_counter() - t0
    print(f"{len(frames)} frames, {lap.n_gt} GT, {lap.n_pred} predictions")
    print(f"evaluate_lap (25 thresholds): {t_eval:.2f} s, L-mAP {lap.lmap:.2f}")
    print(f"lmap_interval ({args.n_boot} replicates, {ci.n_units} {ci.unit}s): {t_boot:.2f} s, "
          f"[{ci.low:.2f}, {ci.high:.2f}], estimate {ci.estimate:.2f}")
    print(f"ratio: {t_boot / t_eval:.1f}x one evaluation")


if __name__ == "__main__":
    main()
