"""Per-dataset normalisation statistics (mean, std over RGB in 0..1), from the authors' code."""

from __future__ import annotations

DATASET_STATS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "upcount": (
        (0.44356189, 0.44594052, 0.41271554),
        (0.21697577, 0.20454077, 0.21697334),
    ),
    "dronecrowd": (
        (0.38051389, 0.38728308, 0.37517634),
        (0.23425215, 0.2339074, 0.24194536),
    ),
}
