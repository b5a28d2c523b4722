"""The training-free blob detector and its tuning on a validation split."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from dotloc.baselines import BlobDetector, tune_blob_detector
from dotloc.errors import ConfigError, DataError


def synthetic(
    seed: int, n: int = 25, size: tuple[int, int] = (240, 320), radius: int = 3
) -> tuple[np.ndarray, np.ndarray]:
    """A bright noisy RGB image with ``n`` dark discs ("heads") at known, separated points."""
    rng = np.random.default_rng(seed)
    h, w = size
    image = rng.integers(150, 175, (h, w, 3)).astype(np.uint8)
    points: list[tuple[int, int]] = []
    while len(points) < n:
        p = (int(rng.integers(12, w - 12)), int(rng.integers(12, h - 12)))
        if all((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 > 20**2 for q in points):
            points.append(p)
    for x, y in points:
        cv2.circle(image, (x, y), radius, (40, 35, 30), -1)
    return image, np.array(points, dtype=np.float64)


def test_detects_dark_discs_in_image_pixels() -> None:
    image, gt = synthetic(0)
    det = BlobDetector(sigma=2.0, threshold=0.05)(image)
    assert det.shape == (25, 3) and det.dtype == np.float64
    assert np.all(np.diff(det[:, 2]) <= 0)  # highest score first
    d = np.sqrt(((det[:, None, :2] - gt[None]) ** 2).sum(-1))
    assert d.min(axis=1).max() <= 1.0  # every detection sits on a disc centre (x = column)
    assert len(BlobDetector(sigma=2.0, threshold=0.05, polarity="bright")(image)) < 25
    assert len(BlobDetector(sigma=2.0, threshold=0.05, max_points=10)(image)) == 10
    grey = BlobDetector(sigma=2.0, threshold=0.05, channel="grey")
    assert len(grey(image)) == 25 and len(grey(image[:, :, 1])) == 25


def test_tuning_picks_the_head_scale_and_reports_every_combination() -> None:
    samples = [(*synthetic(k), 0, k) for k in range(3)]
    det, table = tune_blob_detector(samples, sigmas=(0.7, 2.0, 6.0), thresholds=(0.02, 0.05, 0.3))
    assert isinstance(det, BlobDetector) and det.sigma == 2.0 and det.threshold < 0.3
    assert len(table) == 9 and sum(r["selected"] for r in table) == 1
    chosen = next(r for r in table if r["selected"])
    assert chosen["lmap"] == max(r["lmap"] for r in table)
    assert chosen["f1@5"] == pytest.approx(1.0) and chosen["mae"] == 0.0
    assert {"sigma", "polarity", "threshold", "lmap", "ap@10", "recall@5", "n_pred"} <= set(chosen)


def test_bad_parameters_and_inputs() -> None:
    with pytest.raises(ConfigError, match="sigma"):
        BlobDetector(sigma=0)
    with pytest.raises(ConfigError, match="threshold"):
        BlobDetector(threshold=0)
    with pytest.raises(ConfigError, match="polarity"):
        BlobDetector(polarity="both")
    with pytest.raises(DataError, match="uint8"):
        BlobDetector()(np.zeros((8, 8, 3), dtype=np.float32))
    with pytest.raises(DataError, match="no samples"):
        tune_blob_detector([])
    with pytest.raises(DataError, match="Sample 0"):
        tune_blob_detector([("not", "a sample")])
    with pytest.raises(ConfigError, match="select_by"):
        tune_blob_detector([], select_by="mae")
