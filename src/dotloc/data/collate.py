"""Batching samples whose point counts differ."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch.utils.data import default_collate


def collate_samples(samples: Sequence[dict[str, Any] | None]) -> dict[str, Any]:
    """Stack network-ready samples (see :mod:`dotloc.data.pipeline`) into a batch dict.

    ``image`` (B, 3, H, W); ``points`` and ``orig_points`` lists of (N_i, 2) tensors;
    ``point_altitude`` a list of (N_i,) tensors;
    ``altitude`` (B,) float32; ``sequence``, ``frame``, ``index`` (B,) long; ``orig_size``
    (B, 2) long (w, h); ``scale`` (B, 2) float32; ``content_size`` (B, 2) long (w, h); ``stem``, ``sequence_name`` lists of str.

    ``None`` entries (samples skipped with ``on_error=skip`` in evaluation) are left out, so B
    can be smaller than the batch size, and 0 when every sample of the batch was skipped.
    """
    kept = [s for s in samples if s is not None]
    if not kept:
        return {
            "image": torch.zeros(0, 3, 0, 0),
            "points": [],
            "point_altitude": [],
            "orig_points": [],
            "altitude": torch.zeros(0),
            "sequence": torch.zeros(0, dtype=torch.long),
            "frame": torch.zeros(0, dtype=torch.long),
            "index": torch.zeros(0, dtype=torch.long),
            "orig_size": torch.zeros(0, 2, dtype=torch.long),
            "scale": torch.zeros(0, 2),
            "content_size": torch.zeros(0, 2, dtype=torch.long),
            "stem": [],
            "sequence_name": [],
        }
    batch = {
        # default_collate stacks straight into shared memory inside a loader worker
        "image": default_collate([s["image"] for s in kept]),
        "points": [s["points"] for s in kept],
        "point_altitude": [s["point_altitude"] for s in kept],
        "altitude": torch.tensor([s["altitude"] for s in kept], dtype=torch.float32),
        "sequence": torch.tensor([s["sequence"] for s in kept], dtype=torch.long),
        "frame": torch.tensor([s["frame"] for s in kept], dtype=torch.long),
        "index": torch.tensor([s["index"] for s in kept], dtype=torch.long),
        "orig_size": torch.tensor([s["orig_size"] for s in kept], dtype=torch.long),
        "scale": torch.tensor([s["scale"] for s in kept], dtype=torch.float32),
        "content_size": torch.tensor(
            [s.get("content_size", s["image"].shape[:0:-1]) for s in kept], dtype=torch.long
        ),
        "stem": [s["stem"] for s in kept],
        "sequence_name": [s["sequence_name"] for s in kept],
    }
    if all("orig_points" in s for s in kept):
        batch["orig_points"] = [s["orig_points"] for s in kept]
    return batch
