"""Normalisation statistics (mean, std over RGB in 0..1), the one table of them.

``DATASET_STATS``: per dataset, from the authors' code (also the published models'
normalisation). ``IMAGENET_STATS``: the encoders' pretraining statistics, the default of a
dataset that brings none (``data=points_csv``; set ``data.mean`` / ``data.std`` for your own).
"""

from __future__ import annotations

Stats = tuple[tuple[float, float, float], tuple[float, float, float]]

DATASET_STATS: dict[str, Stats] = {
    "upcount": (
        (0.44356189, 0.44594052, 0.41271554),
        (0.21697577, 0.20454077, 0.21697334),
    ),
    "dronecrowd": (
        (0.38051389, 0.38728308, 0.37517634),
        (0.23425215, 0.2339074, 0.24194536),
    ),
}

IMAGENET_STATS: Stats = ((0.485, 0.456, 0.406), (0.229, 0.224, 0.225))
