"""Raw samples to network-ready samples: (mosaic,) augmentation, pad / resize, normalisation.

A transformed sample is a dict:

- ``image``: float32 3 x H x W normalised (uint8 when normalisation is left to the device);
- ``points``: (N, 2) float32 tensor in network-input pixels;
- ``point_altitude``: (N,) float32 tensor, the altitude of the frame each point comes from
  (a mosaic mixes frames); ``altitude`` float (nan if unknown or a mosaic), ``sequence`` (int id), ``sequence_name``,
  ``frame``, ``index`` (position in the dataset), ``stem``, ``orig_size`` (w, h),
  ``scale`` (sx, sy): original pixels per network-input pixel; ``content_size`` (w, h): the
  picture at the top left of ``image`` (the rest is the black padding to the network input);
- ``orig_points``: (M, 2) float32 tensor of the ground truth in original frame pixels, as the
  label file has it (not clipped, untouched by any transform; evaluation splits only).
"""

from __future__ import annotations

from typing import Any

import albumentations as A
import numpy as np
import torch
from torch.utils.data import Dataset

from dotloc.data.augment import augment, seed_augmentation
from dotloc.data.issues import IssueLog, warn
from dotloc.data.mosaic import with_altitude
from dotloc.data.network_input import Normalizer, fit_to_network, to_chw_uint8
from dotloc.data.seeding import SampleRandom
from dotloc.errors import ConfigError, DataError

ON_ERROR = ("raise", "skip")


class DotDataset(Dataset):
    """Network-ready samples of a raw-sample dataset (a reader, or a mosaic over one).

    Args:
        source: dataset of raw samples (see :mod:`dotloc.data.frames`).
        image_size: network input (w, h).
        pad_mode: ``pad`` or ``resize`` (see :mod:`dotloc.data.network_input`).
        normalizer: mean / std normalisation; None returns uint8 images.
        augmentation: training Compose (see :func:`dotloc.data.augment.build_augmentation`).
        train: unreadable samples are replaced by random others (``skip``), not dropped.
        keep_orig_points: add ``orig_points`` (evaluation ground truth).
        on_error: ``raise`` the DataError of an unreadable sample, or ``skip`` it with a warning
            (training: another sample takes its place; evaluation: the sample is left out of its
            batch, see :func:`dotloc.data.collate.collate_samples`).
        issues: where skipped samples are counted.
    """

    def __init__(
        self,
        source: Dataset,
        image_size: tuple[int, int],
        pad_mode: str = "pad",
        normalizer: Normalizer | None = None,
        augmentation: A.Compose | None = None,
        train: bool = False,
        keep_orig_points: bool = False,
        on_error: str = "raise",
        issues: IssueLog | None = None,
    ) -> None:
        if on_error not in ON_ERROR:
            raise ConfigError(f"data.on_error: got {on_error!r}; choose one of {ON_ERROR}")
        self.source = source
        self.image_size = (int(image_size[0]), int(image_size[1]))
        self.pad_mode = pad_mode
        self.normalizer = normalizer
        self.augmentation = augmentation
        self.train = train
        self.keep_orig_points = keep_orig_points
        self.on_error = on_error
        self.issues = issues if issues is not None else IssueLog(getattr(source, "name", "data"))
        self.random = SampleRandom(salt=2)

    def __len__(self) -> int:
        return len(self.source)

    def set_epoch(self, epoch: int) -> None:
        """Draw mosaic and augmentation for ``epoch`` (see :mod:`dotloc.data.seeding`)."""
        self.random.set_epoch(epoch)
        if hasattr(self.source, "set_epoch"):
            self.source.set_epoch(epoch)

    def __getitem__(self, index: int) -> dict[str, Any] | None:
        rng = self.random.generator(index)
        if self.augmentation is not None:
            seed_augmentation(self.augmentation, rng)
        raw = self._load(index, rng)
        return None if raw is None else self.transform(raw)

    def __getitems__(self, indices: list[int]) -> list[dict[str, Any] | None]:
        """A batch; in training with mosaic ``partners=batch`` each frame is decoded once and
        the mosaics take their partners from the batch (see :class:`MosaicDataset`)."""
        shares = getattr(self.source, "shares_batch", None)
        if not self.train or shares is None or not shares(len(indices)):
            return [self[int(i)] for i in indices]
        rngs = [self.random.generator(int(i)) for i in indices]
        seeds = [int(rng.integers(2**63)) for rng in rngs]  # what seed_augmentation draws
        pending = iter(rngs)
        raws = self.source.batch(
            indices, lambda index: self._load(index, next(pending), self.source.source)
        )
        samples = []
        for seed, raw in zip(seeds, raws):
            if self.augmentation is not None:
                seed_augmentation(self.augmentation, seed)
            samples.append(self.transform(raw))
        return samples

    def _load(
        self, index: int, rng: np.random.Generator, source: Dataset | None = None
    ) -> dict[str, Any] | None:
        source = self.source if source is None else source
        for attempt in range(10):
            try:
                return source[index]
            except DataError as error:
                if self.on_error != "skip":
                    raise
                self.issues.add("skipped")
                warn(f"on_error=skip: sample {index} skipped: {error}")
                if not self.train:
                    return None
                index = int(rng.integers(len(source)))
        raise DataError(
            f"{getattr(self.source, 'name', 'dataset')}: 10 samples in a row could not be read; "
            "the dataset looks broken"
        )

    def transform(self, raw: dict[str, Any]) -> dict[str, Any]:
        """One raw sample -> one network-ready sample (augmented when training)."""
        image, points = raw["image"], with_altitude(raw)
        if self.train:
            image, points = augment(self.augmentation, image, points)
        point_altitude = points[:, 2]
        content = (int(image.shape[1]), int(image.shape[0]))
        if self.pad_mode != "pad":
            content = self.image_size
        image, points, fit_scale = fit_to_network(
            image, np.ascontiguousarray(points[:, :2]), self.image_size, self.pad_mode, raw.get("path", "image")
        )
        raw_sx, raw_sy = raw.get("scale", (1.0, 1.0))
        sample = {
            "image": self.normalizer(image) if self.normalizer is not None else to_chw_uint8(image),
            "points": torch.from_numpy(np.ascontiguousarray(points, dtype=np.float32)),
            "point_altitude": torch.from_numpy(np.ascontiguousarray(point_altitude, dtype=np.float32)),
            "altitude": float(raw["altitude"]),
            "sequence": int(raw["sequence_id"]),
            "sequence_name": str(raw["sequence"]),
            "frame": int(raw["frame"]),
            "index": int(raw["index"]),
            "stem": str(raw["stem"]),
            "orig_size": tuple(int(v) for v in raw["orig_size"]),
            "scale": (raw_sx * fit_scale[0], raw_sy * fit_scale[1]),
            "content_size": content,
        }
        if self.keep_orig_points:
            if "label_points" in raw:  # as written in the label file, like the toolkit reads them
                orig = np.asarray(raw["label_points"], dtype=np.float32).reshape(-1, 2)
            else:
                orig = raw["points"] * np.array([raw_sx, raw_sy], dtype=np.float32)
            sample["orig_points"] = torch.from_numpy(np.ascontiguousarray(orig))
        return sample
