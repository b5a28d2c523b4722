"""A split's images and ground truth, as the data module's evaluation loader delivers them.

``data`` is the mapping of a ``conf/data/*.yaml`` node: the data module is built from it with
Hydra's ``instantiate``, as training builds it (its ``_target_``; a plain mapping without one
builds a :class:`~dotloc.data.DotDataModule`). Images come padded or resized to
``data.image_size``; each sample's ``scale`` and ``orig_size`` bring points back to original
frame pixels. The ground truth is the loader's ``orig_points``: the label file's points as
written (unclipped, as the toolkit scores them), read once with the images.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import torch
from hydra.utils import instantiate
from torch.utils.data import DataLoader, Subset
from tqdm.auto import tqdm

from dotloc.data.collate import collate_samples
from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.frames import Frame

EVAL_SPLITS = ("val", "test")
DATAMODULE = "dotloc.data.DotDataModule"


def build_datamodule(data: Mapping[str, Any], **overrides: Any) -> Any:
    """The data module of a data config node or mapping, ``overrides`` on top (``instantiate``
    of its ``_target_``, default :class:`~dotloc.data.DotDataModule`).

    Raises:
        ConfigError: a key the data module does not take (or what its constructor refuses).
    """
    node = {"_target_": DATAMODULE, **dict(data), **overrides, "_partial_": True}
    make = instantiate(node, _convert_="all")  # a partial: its errors come unwrapped
    try:
        return make()
    except TypeError as err:
        raise ConfigError(f"data: {err}; see conf/data/*.yaml for the known keys.") from None


def check_image_split(split: str) -> None:
    """Images are evaluated on ``val`` or ``test`` only (the training loader augments)."""
    if split not in EVAL_SPLITS:
        raise ConfigError(
            f"split={split!r}: images are evaluated on {' or '.join(EVAL_SPLITS)} (the training "
            f"loader augments); prediction files (preds=DIR) can be scored on any split."
        )


def stage_of(split: str) -> str:
    """The Lightning stage that sets up ``split`` (``test`` or ``validate``)."""
    return "test" if split == "test" else "validate"


def split_loader(datamodule: Any, split: str, limit: int | None = None) -> DataLoader:
    """The data module's loader of ``split`` (``val`` or ``test``), set up; with ``limit``, one
    over that many images spread evenly over the split (all when it holds no more)."""
    check_image_split(split)
    datamodule.prepare_data()
    datamodule.setup(stage_of(split))
    loader = datamodule.test_dataloader() if split == "test" else datamodule.val_dataloader()
    dataset = loader.dataset
    if limit is None or limit >= len(dataset):
        return loader
    picks = np.unique(np.linspace(0, len(dataset) - 1, int(limit)).round().astype(int)).tolist()
    return DataLoader(
        Subset(dataset, picks),
        batch_size=loader.batch_size,
        shuffle=False,
        num_workers=datamodule.num_workers,
        collate_fn=collate_samples,
    )


def batches(loader: Any, desc: str, progress: bool) -> Iterator[Mapping[str, Any]]:
    """The loader's non-empty batches, with a progress bar when ``progress``."""
    for batch in tqdm(loader, desc=desc, unit="batch", disable=not progress, dynamic_ncols=True):
        if batch["stem"]:
            yield batch


def samples(batch: Mapping[str, Any]) -> Iterator[dict[str, Any]]:
    """The samples of a collated evaluation batch: index ``i`` in it, ``stem``, ``sequence``,
    ``frame``, ``scale``, ``size`` (original w, h) and ``gt`` (``orig_points``, float64)."""
    for i, stem in enumerate(batch["stem"]):
        yield {
            "i": i,
            "stem": stem,
            "sequence": batch["sequence_name"][i],
            "frame": int(batch["frame"][i]),
            "scale": [float(v) for v in batch["scale"][i]],
            "size": [int(v) for v in batch["orig_size"][i]],
            "gt": batch["orig_points"][i].numpy().astype(np.float64),
        }


def frame_images(batch: Mapping[str, Any]) -> Iterator[tuple[dict[str, Any], np.ndarray]]:
    """(sample, H x W x 3 uint8 RGB image) of a uint8 batch, the padding cut off;
    ``sample["points"]`` is the GT in the image's pixels (clipped, as the loader gives it)."""
    images = batch["image"]
    if images.dtype != torch.uint8:
        raise DataError("The blob baseline needs uint8 images (normalize_on_device=True).")
    for sample in samples(batch):
        (sx, sy), (w, h) = sample["scale"], sample["size"]
        image = images[sample["i"]]
        valid_h = min(image.shape[1], math.ceil(h / sy - 1e-6))
        valid_w = min(image.shape[2], math.ceil(w / sx - 1e-6))
        hwc = image[:, :valid_h, :valid_w].permute(1, 2, 0).contiguous().numpy()
        sample["points"] = batch["points"][sample["i"]].numpy().astype(np.float64)
        yield sample, hwc


def to_frame_pixels(
    points: np.ndarray, scale: Sequence[float], size: Sequence[int]
) -> tuple[np.ndarray, int]:
    """(N, 3) points of a network-input image in original frame pixels, those in the padding
    (x >= width or y >= height) dropped and the others clipped into ``[0, W-1] x [0, H-1]``
    (a cell-centre offset or refinement in the frame's last partial cell reaches past it);
    returns them and how many were dropped."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    xy = points[:, :2] * np.asarray(scale, dtype=np.float64)
    keep = (xy[:, 0] < size[0]) & (xy[:, 1] < size[1])
    inside = np.clip(xy[keep], 0, np.asarray(size, dtype=np.float64) - 1)
    out = np.column_stack([inside, points[keep, 2]])
    return out, int(len(points) - keep.sum())


def sample_frame(sample: Mapping[str, Any], pred: np.ndarray) -> Frame:
    """The scored :class:`Frame` of a sample (:func:`samples`) and its predictions."""
    return Frame(
        sample["sequence"],
        sample["frame"],
        sample["gt"],
        pred,
        image_size=tuple(sample["size"]),
        name=sample["stem"],
    )
