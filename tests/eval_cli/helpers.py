"""Helpers of the eval tests: dot-image trees in the UP-COUNT layout and an exact stand-in model."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from dotloc.evaluation.prediction_files import write_prediction_file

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
    ``images=False`` writes the label files and split files only.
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


class PeakModel(nn.Module):
    """A stand-in network: logits high exactly in the mask cells that hold a bright pixel.

    Channel 0 max-pooled by ``factor`` (cells of ceil(H/f) x ceil(W/f), like DotNet), so a white
    pixel at (x, y) becomes the point (x // f * f, y // f * f). With ``padding_peak`` it also
    fires in the bottom-right cell of every input (in the padding of a padded frame).
    """

    def __init__(self, factor: int = 4, padding_peak: bool = False) -> None:
        super().__init__()
        self.factor = factor
        self.readout = "sigmoid"
        self.padding_peak = padding_peak
        self.register_buffer("mean", torch.zeros(3))
        self.register_buffer("std", torch.ones(3))

    def normalize(self, images: torch.Tensor) -> torch.Tensor:
        x = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return (x - self.mean.view(1, -1, 1, 1)) / self.std.view(1, -1, 1, 1)

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        pooled = F.max_pool2d(x[:, :1], self.factor, ceil_mode=True)
        logits = 20.0 * pooled - 10.0
        if self.padding_peak:
            logits[..., -1, -1] = 10.0
        return [logits]
