"""Mean signed localisation error of a set of predictions: where points sit relative to heads.

Predictions (``<stem>_loc.txt``, as written by ``src/eval.py``) are matched one-to-one to the
ground truth of the same frame by distance (closest pairs first, within ``--radius`` px, only
predictions at or above ``--threshold``); the matched pairs' mean and median of pred - gt in x
and y show a systematic offset, such as the (f - 1) / 2 px of the authors' cell mapping.

    python benchmarks/point_bias.py logs/eval/runs/<run>/predictions data/synthetic --split test
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from dotloc.data.labels import read_points
from dotloc.evaluation.prediction_files import prediction_path, read_prediction_file
from dotloc.matching import match_within_radius


def signed_errors(
    pred_dir: Path, root: Path, split: str, radius: float, threshold: float
) -> np.ndarray:
    """(K, 2) pred - gt of the matched pairs over all labelled frames of ``split``."""
    sequences = (root / f"{split}.txt").read_text().split()
    errors = []
    for sequence in sequences:
        for label in sorted((root / "labels" / sequence).glob("*.txt")):
            gt = read_points(label)
            path = prediction_path(pred_dir, label.stem)
            if not path.exists():
                raise SystemExit(f"no prediction file {path} for label {label}")
            pred = read_prediction_file(path)
            pred = pred[pred[:, 2] >= threshold]
            if len(gt) == 0 or len(pred) == 0:
                continue
            match_pred, _ = match_within_radius(torch.from_numpy(pred), torch.from_numpy(gt), radius)
            keep = match_pred >= 0
            errors.append(pred[keep.numpy(), :2] - gt[match_pred[keep].numpy()])
    return np.concatenate(errors) if errors else np.zeros((0, 2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("predictions", type=Path, help="folder of <stem>_loc.txt files")
    parser.add_argument("root", type=Path, help="dataset root in the UP-COUNT layout")
    parser.add_argument("--split", default="test")
    parser.add_argument("--radius", type=float, default=6.0)
    parser.add_argument("--threshold", type=float, default=0.0)
    args = parser.parse_args()
    err = signed_errors(args.predictions, args.root, args.split, args.radius, args.threshold)
    if len(err) == 0:
        raise SystemExit("no matched pairs: check the folders, --radius and --threshold")
    mean, median, absolute = err.mean(0), np.median(err, 0), np.abs(err).mean(0)
    print(f"{len(err)} matched pairs within {args.radius:g} px")
    print(f"pred - gt  mean   x {mean[0]:+.3f}  y {mean[1]:+.3f} px")
    print(f"pred - gt  median x {median[0]:+.3f}  y {median[1]:+.3f} px")
    print(f"|pred - gt| mean  x {absolute[0]:.3f}  y {absolute[1]:.3f} px")


if __name__ == "__main__":
    main()
