"""Helpers of the eval tests: dot-image trees in the UP-COUNT layout, prediction files; the
exact stand-in model is the shared :class:`tests.conftest.PeakModel`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np

from dotloc.evaluation.prediction_files import write_prediction_file
from tests.conftest import PeakModel

__all__ = ["PeakModel", "stem", "with_confidence", "write_dot_tree", "write_predictions"]

Points = Sequence[Sequence[float]]


def stem(sequence: str, frame: int, altitude: float = 50.0) -> str:
    """The UP-COUNT image stem of a frame."""
    return f"{sequence}__{frame:04d}__{altitude:.1f}"


def write_dot_tree(
    root: Path,
    splits: Mapping[str, Mapping[str, Sequence[Points]]],
    size: tuple[int, int] = (64, 48),
    dark: bool = False,
    images: bool = True,
) -> dict[str, np.ndarray]:
    """An UP-COUNT tree whose PNG frames show each GT point as a dot; returns stem -> GT.

    ``dark=False``: one white pixel per point on black (what :class:`PeakModel` finds exactly);
    ``dark=True``: a dark 3 x 3 square per point on a light background (a blob for the DoG).
    ``images=False`` writes the label files and split files only. Points outside the frame
    are written to the label file but not drawn.
    """
    width, height = size
    gt: dict[str, np.ndarray] = {}
    for split, sequences in splits.items():
        root.mkdir(parents=True, exist_ok=True)
        (root / f"{split}.txt").write_text("".join(f"{s}\n" for s in sequences))
        for sequence, frames in sequences.items():
            for index, points in enumerate(frames):
                name = stem(sequence, index)
                pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
                gt[name] = pts
                label = root / "labels" / sequence / f"{name}.txt"
                label.parent.mkdir(parents=True, exist_ok=True)
                label.write_text("".join(f"{x:g} {y:g}\n" for x, y in pts))
                if not images:
                    continue
                image = np.full((height, width, 3), 200 if dark else 0, np.uint8)
                for x, y in pts.astype(int):
                    if not (0 <= x < width and 0 <= y < height):
                        continue
                    if dark:
                        image[max(0, y - 1) : y + 2, max(0, x - 1) : x + 2] = 20
                    else:
                        image[y, x] = 255
                path = root / "images" / sequence / f"{name}.png"
                path.parent.mkdir(parents=True, exist_ok=True)
                cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    return gt


def write_predictions(pred_dir: Path, preds: Mapping[str, np.ndarray]) -> Path:
    """One ``<stem>_loc.txt`` per entry."""
    for name, pred in preds.items():
        write_prediction_file(pred_dir / f"{name}_loc.txt", pred)
    return pred_dir


def with_confidence(points: np.ndarray, shift: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """(N, 3) predictions at ``points + shift`` with distinct confidences 0.9, 0.89, ..."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2) + np.asarray(shift)
    conf = 0.9 - 0.01 * np.arange(len(pts))
    return np.column_stack([pts, conf])
