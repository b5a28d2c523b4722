"""Batching samples whose point counts differ."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch.utils.data import default_collate, get_worker_info


def stack_images(images: Sequence[torch.Tensor]) -> torch.Tensor:
    """(3, H, W) images -> (B, 3, H, W), in shared memory inside a loader worker.

    Channels-last views (:func:`~dotloc.data.network_input.to_chw_uint8`) are stacked in that
    order, one plain copy per image; the batch then has channels-last strides (same values,
    same shape) and is made contiguous on the device. Anything else goes to default_collate.
    """
    first = images[0]
    channels_last = all(
        image.dim() == 3 and image.shape == first.shape and image.dtype == first.dtype
        and image.permute(1, 2, 0).is_contiguous()
        for image in images
    )
    if not channels_last or first.is_contiguous():
        return default_collate(list(images))
    channels, height, width = first.shape
    shape = (len(images), height, width, channels)
    if get_worker_info() is not None:  # straight into shared memory, as default_collate does
        storage = first._typed_storage()._new_shared(len(images) * first.numel(), device=first.device)
        out = first.new(storage).view(shape)
    else:
        out = torch.empty(shape, dtype=first.dtype, device=first.device)
    torch.stack([image.permute(1, 2, 0) for image in images], 0, out=out)
    return out.permute(0, 3, 1, 2)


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
        "image": stack_images([s["image"] for s in kept]),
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
