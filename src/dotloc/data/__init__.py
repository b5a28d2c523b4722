"""Data: the dataset layouts (:mod:`~dotloc.data.registry`), augmentation, mosaic, and the
LightningDataModule.

``DotDataModule`` is imported on first use, so that the readers and the synthetic generator's
worker processes do not pay for importing Lightning.
"""

from typing import Any

from dotloc.data.augment import AugmentConfig, build_augmentation
from dotloc.data.collate import collate_samples
from dotloc.data.dronecrowd import DroneCrowdDataset, dronecrowd_records, fold_clips
from dotloc.data.folder import ImageFolderDataset, find_images
from dotloc.data.frames import FrameDataset, FrameLabels, FrameRecord
from dotloc.data.images import IMAGE_SUFFIXES, jpeg_decoder, read_image
from dotloc.data.issues import DataWarning, IssueLog
from dotloc.data.labels import clip_points, read_mat_points, read_points
from dotloc.data.mosaic import MosaicConfig, MosaicDataset, mosaic
from dotloc.data.network_input import Normalizer, fit_to_network, normalize_batch
from dotloc.data.pipeline import DotDataset
from dotloc.data.points_csv import PointsCsvDataset, points_csv_records
from dotloc.data.registry import (
    DATASETS,
    DatasetSpec,
    get_dataset,
    parse_frame_name,
    read_split_labels,
)
from dotloc.data.stats import DATASET_STATS, IMAGENET_STATS
from dotloc.data.upcount import UpCountDataset, upcount_records

__all__ = [
    "DATASETS",
    "DATASET_STATS",
    "IMAGENET_STATS",
    "IMAGE_SUFFIXES",
    "AugmentConfig",
    "DataWarning",
    "DatasetSpec",
    "DotDataModule",
    "DotDataset",
    "DroneCrowdDataset",
    "FrameDataset",
    "FrameLabels",
    "FrameRecord",
    "ImageFolderDataset",
    "IssueLog",
    "MosaicConfig",
    "MosaicDataset",
    "Normalizer",
    "PointsCsvDataset",
    "UpCountDataset",
    "build_augmentation",
    "clip_points",
    "collate_samples",
    "dronecrowd_records",
    "find_images",
    "fit_to_network",
    "fold_clips",
    "get_dataset",
    "jpeg_decoder",
    "mosaic",
    "normalize_batch",
    "parse_frame_name",
    "points_csv_records",
    "read_image",
    "read_mat_points",
    "read_points",
    "read_split_labels",
    "upcount_records",
]


def __getattr__(name: str) -> Any:
    if name == "DotDataModule":
        # imported on first use for speed: readers and generator workers skip Lightning
        from dotloc.data import datamodule

        return getattr(datamodule, name)
    raise AttributeError(f"module 'dotloc.data' has no attribute {name!r}")
