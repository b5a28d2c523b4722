"""The LightningDataModule: readers, mosaic, augmentation and loaders of one dataset.

Training: reader -> mosaic (p 0.8) -> augmentation that moves pixels and points -> pad / resize
in the loader workers, then on the device (``on_after_batch_transfer``) noise, colour and gamma
(``augment.photometric=device``, the default; ``cpu`` runs them in the workers) -> normalise.
Validation, test and prediction: reader -> pad / resize -> normalise. Batches are dicts, see
:func:`dotloc.data.collate.collate_samples`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import cv2
import torch
from lightning.pytorch import LightningDataModule
from torch.utils.data import DataLoader, Dataset

from dotloc.data.augment import AugmentConfig, build_augmentation
from dotloc.data.collate import collate_samples
from dotloc.data.device_augment import DevicePhotometric
from dotloc.data.folder import ImageFolderDataset
from dotloc.data.frame_cache import frame_cache
from dotloc.data.frames import SIZE_MISMATCH, FrameDataset
from dotloc.data.issues import IssueLog
from dotloc.data.loader_worker import init_worker
from dotloc.data.mosaic import MosaicConfig, MosaicDataset
from dotloc.data.network_input import PAD_MODES, Normalizer, normalize_batch
from dotloc.data.pipeline import ON_ERROR, DotDataset
from dotloc.data.registry import DATASETS, DatasetSpec, ReadOptions, get_dataset
from dotloc.data.seeding import EpochSampler
from dotloc.errors import ConfigError, DataError

__all__ = ["DATASETS", "DotDataModule", "auto_workers"]

#: ``num_workers: auto`` takes at most this many loader workers per training process.
MAX_AUTO_WORKERS = 12


def auto_workers(cores: int | None = None, processes: int | None = None) -> int:
    """Loader workers for ``num_workers: auto``: the cores this process may use (its CPU
    affinity), shared by the ``processes`` training processes of the node (``LOCAL_WORLD_SIZE``,
    1 outside DDP), one core each left to the training process, at most
    :data:`MAX_AUTO_WORKERS`."""
    if cores is None:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if processes is None:
        processes = int(os.environ.get("LOCAL_WORLD_SIZE", "1") or 1)
    per_process = int(cores or 1) // max(1, int(processes))
    return max(0, min(MAX_AUTO_WORKERS, per_process - 1))
_STAGE_SPLITS = {
    "fit": ("train", "val"),
    "validate": ("val",),
    "test": ("test",),
    "predict": ("predict",),
    None: ("train", "val", "test"),
}
_SPLIT_ROLE = {
    "train": "List the training sequences in it (or check data.root).",
    "val": "Training validates every epoch on it: checkpoint selection and early stopping "
    "follow its metric (monitor.metric). List validation sequences in it.",
    "test": "The best checkpoint is tested on it after training; list test sequences in it, or "
    "add test=false to train without testing.",
}


def _pair(value: Any, option: str) -> tuple[int, int]:
    try:
        width, height = (int(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigError(f"data.{option}: must be [width, height], got {value!r}") from None
    if width < 1 or height < 1:
        raise ConfigError(f"data.{option}: must be positive, got {value!r}")
    return width, height


class DotDataModule(LightningDataModule):
    """Loaders of one dataset of :mod:`dotloc.data.registry` for dot localisation.

    Args:
        dataset: a registered name: ``upcount``, ``dronecrowd``, ``synthetic`` (UP-COUNT
            layout, generated into ``root`` by :func:`dotloc.data.synthetic.ensure_synthetic`
            from ``synthetic``) or ``points_csv`` (a folder of images + points.csv).
        root: the dataset folder.
        image_size: network input (w, h), e.g. (3840, 2176).
        mask_size: target mask (w, h), e.g. (960, 544); ``image_size / mask_size`` is the factor.
        batch_size: training batch size; ``eval_batch_size`` for the other loaders (default same).
        num_workers: loader processes (persistent when > 0), or ``auto`` (:func:`auto_workers`:
            the process's cores less one, shared under DDP, at most 12).
        pin_memory: page-locked batches for faster copies to the GPU; None: when CUDA is
            available.
        prefetch_factor: batches each worker prepares ahead (with workers only).
        cache: ``none``, or ``uint8``: every decoded frame kept once as an array under
            ``cache_dir`` (None: ``~/.cache/dotloc/frames``) and read back from there, see
            :mod:`dotloc.data.frame_cache`.
        augment: :class:`~dotloc.data.augment.AugmentConfig` fields.
        mosaic: :class:`~dotloc.data.mosaic.MosaicConfig` fields (``p``, ``split_range``).
        fold: DroneCrowd: the authors' fold 0..4, or None for the official split.
        train_every_nth: keep every n-th training frame (the authors: 4 on DroneCrowd).
        pad_mode: ``pad`` (the paper) or ``resize`` (the authors' code) to ``image_size``.
        frame_size: expected (w, h) of the frames (None: any); ``on_size_mismatch`` says what to
            do with others: ``raise``, ``resize`` or ``pad``.
        mean, std: RGB normalisation in 0..1; None: the dataset's own (synthetic: its manifest).
        normalize_on_device: loaders yield uint8 images and :meth:`on_after_batch_transfer`
            normalises them on the device (4x less to copy and no float work in the workers).
            The training loader always does with ``augment.photometric=device``.
        on_error: ``raise`` on an unreadable sample, or ``skip`` it with a warning (counted and
            reported when a stage ends).
        max_samples: keep the first n frames of every split (int) or per split (dict).
        predict_path: folder, glob or file of images for the predict loader.
        synthetic: the generator's options (dataset ``synthetic`` only).
        drop_last: drop the last incomplete training batch (kept when the set is smaller than
            one batch, so tiny sets still train).
        test_styles: synthetic set: ``in_style`` tests on ``test.txt`` (the style families
            training uses), ``held_out`` on ``test_held_out.txt`` (families training never sees).
        stream: synthetic set only: training frames rendered afresh every epoch in the loader
            workers (:class:`~dotloc.data.stream.StreamOptions` fields), in place of
            the set's training split; validation and test read the set's files. None: the files.
    """

    def __init__(
        self,
        dataset: str,
        root: str | Path,
        image_size: Sequence[int],
        mask_size: Sequence[int],
        batch_size: int = 8,
        num_workers: int | str = 4,
        augment: Mapping[str, Any] | None = None,
        mosaic: Mapping[str, Any] | None = None,
        fold: int | None = None,
        train_every_nth: int = 1,
        pad_mode: str = "pad",
        frame_size: Sequence[int] | None = None,
        on_size_mismatch: str = "raise",
        mean: Sequence[float] | None = None,
        std: Sequence[float] | None = None,
        normalize_on_device: bool = False,
        on_error: str = "raise",
        max_samples: int | Mapping[str, int] | None = None,
        predict_path: str | None = None,
        synthetic: Mapping[str, Any] | None = None,
        eval_batch_size: int | None = None,
        drop_last: bool = True,
        train_crop: Sequence[int] | None = None,
        test_styles: str = "in_style",
        pin_memory: bool | None = None,
        prefetch_factor: int = 2,
        cache: str = "none",
        cache_dir: str | Path | None = None,
        stream: Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__()
        spec = get_dataset(dataset)  # raises a ConfigError naming the known datasets
        if pad_mode not in PAD_MODES:
            raise ConfigError(f"data.pad_mode: got {pad_mode!r}; choose one of {PAD_MODES}")
        if on_error not in ON_ERROR:
            raise ConfigError(f"data.on_error: got {on_error!r}; choose one of {ON_ERROR}")
        if on_size_mismatch not in SIZE_MISMATCH:
            raise ConfigError(
                f"data.on_size_mismatch: got {on_size_mismatch!r}; choose one of {SIZE_MISMATCH}"
            )
        if fold not in (None, -1):
            spec.check_fold(fold)
            if fold not in range(spec.folds):
                raise ConfigError(
                    f"data.fold: got {fold!r}; use 0..{spec.folds - 1}, or null for the "
                    "official split"
                )
        if not isinstance(train_every_nth, int) or train_every_nth < 1:
            raise ConfigError(f"data.train_every_nth: got {train_every_nth!r}; use an integer >= 1")
        if (mean is None) != (std is None):
            raise ConfigError("data.mean and data.std: give both, or neither for the dataset's own")
        self.dataset = dataset
        self.root = Path(root)
        self._image_size = _pair(image_size, "image_size")
        self._mask_size = _pair(mask_size, "mask_size")
        fx, fy = (i / m for i, m in zip(self._image_size, self._mask_size))
        if fx != fy or fx != int(fx) or fx < 1:
            raise ConfigError(
                f"data.image_size {list(self._image_size)} / data.mask_size "
                f"{list(self._mask_size)}: must be the same integer factor in x and y"
            )
        self._factor = int(fx)
        self.batch_size = int(batch_size)
        self.eval_batch_size = int(eval_batch_size or batch_size)
        self.num_workers = _workers(num_workers)
        if pin_memory not in (None, True, False):
            raise ConfigError(f"data.pin_memory: true, false or null, got {pin_memory!r}")
        self.pin_memory = torch.cuda.is_available() if pin_memory is None else pin_memory
        if isinstance(prefetch_factor, bool) or not isinstance(prefetch_factor, int) or prefetch_factor < 1:
            raise ConfigError(f"data.prefetch_factor: an integer >= 1, got {prefetch_factor!r}")
        self.prefetch_factor = prefetch_factor
        self.cache = frame_cache(cache, cache_dir)  # checks data.cache
        self.augment_config = AugmentConfig.from_mapping(augment)
        self.train_crop = _pair(train_crop, "train_crop") if train_crop else None
        self.mosaic_config = MosaicConfig.from_mapping(mosaic)
        self.fold = None if fold is None or fold == -1 else int(fold)
        self.train_every_nth = int(train_every_nth)
        self.pad_mode = pad_mode
        self.frame_size = None if frame_size is None else _pair(frame_size, "frame_size")
        self.on_size_mismatch = on_size_mismatch
        self._stats = None if mean is None else (tuple(map(float, mean)), tuple(map(float, std)))
        self.normalize_on_device = bool(normalize_on_device)
        self.on_error = on_error
        self.max_samples = max_samples
        self.predict_path = predict_path
        self.synthetic = dict(synthetic or {})
        self.drop_last = bool(drop_last)
        self.test_styles = _test_styles(dataset, test_styles)
        self.stream = _stream_options(dataset, stream)
        self.datasets: dict[str, DotDataset] = {}
        self._resume_epoch = 0
        self.save_hyperparameters()

    # ---- sizes and statistics -------------------------------------------------------------

    @property
    def image_size(self) -> tuple[int, int]:
        """Network input (w, h)."""
        return self._image_size

    @property
    def mask_size(self) -> tuple[int, int]:
        """Target mask (w, h)."""
        return self._mask_size

    @property
    def factor(self) -> int:
        """Input / mask reduction factor f."""
        return self._factor

    @property
    def mean(self) -> tuple[float, float, float]:
        """RGB mean in 0..1 used for normalisation."""
        return self._resolve_stats()[0]

    @property
    def std(self) -> tuple[float, float, float]:
        """RGB std in 0..1 used for normalisation."""
        return self._resolve_stats()[1]

    @property
    def spec(self) -> DatasetSpec:
        """The dataset's layout (:mod:`dotloc.data.registry`)."""
        return get_dataset(self.dataset)

    def _resolve_stats(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        if self._stats is None:
            spec = self.spec
            root = self._data_root() if spec.stats_of is not None else self.root
            self._stats = spec.normalization(root)
        return self._stats

    def _data_root(self) -> Path:
        """The folder the readers read (generating the synthetic set first when needed)."""
        spec = self.spec
        if spec.prepare is not None:
            return Path(spec.prepare(self.root, self.synthetic))
        if not self.root.is_dir():
            raise DataError(spec.missing_root(self.root))
        return self.root

    # ---- Lightning hooks --------------------------------------------------------------------

    def prepare_data(self) -> None:
        """Generate the synthetic set (once, on the main process); real sets are checked in setup."""
        if self.spec.prepare is not None:
            self._data_root()

    def setup(self, stage: str | None = None) -> None:
        """Build the datasets the stage needs (fit: train + val; validate; test; predict)."""
        if stage not in _STAGE_SPLITS:
            raise ConfigError(f"DotDataModule.setup: unknown stage {stage!r}")
        for split in _STAGE_SPLITS[stage]:
            if split not in self.datasets:
                self.datasets[split] = self.build_dataset(split)

    def check_splits(self, splits: Sequence[str] = ("train", "val", "test")) -> None:
        """Build ``splits`` (if not yet) and refuse any that holds no frame, naming where it
        comes from; a training calls this before it starts, for every split it will read."""
        for split in splits:
            if split not in self.datasets:
                self.datasets[split] = self.build_dataset(split)
            if len(self.datasets[split]) > 0:
                continue
            source = self.spec.split_source(self._data_root(), self.split_file(split), self.fold)
            limit = self._limit(split)
            why = f" data.max_samples={limit} keeps none." if limit is not None and limit < 1 else ""
            role = _SPLIT_ROLE.get(split, "")
            raise DataError(
                f"The {split} split has no frames ({source}).{why} {role}".rstrip()
            )

    def build_dataset(self, split: str) -> DotDataset:
        """The network-ready dataset of ``split`` (train, val, test or predict)."""
        issues = IssueLog(f"{self.dataset}/{split}")
        source = self._reader(split, issues)
        train = split == "train"
        uint8 = self.normalize_on_device or (train and self._photometric_on_device())
        normalizer = None if uint8 else Normalizer(self.mean, self.std)
        if train and self.mosaic_config.p > 0:
            source = MosaicDataset(source, self.mosaic_config, self.on_error, issues)
        size = self.train_crop if (train and self.train_crop) else self.image_size
        return DotDataset(
            source,
            size,
            self.pad_mode,
            normalizer,
            build_augmentation(self.augment_config, size, random_crop=bool(self.train_crop)) if train else None,
            train=train,
            keep_orig_points=split in ("val", "test"),
            on_error=self.on_error,
            issues=issues,
        )

    def _photometric_on_device(self) -> bool:
        config = self.augment_config
        return config.enabled and config.photometric == "device"

    def device_photometric(self) -> DevicePhotometric | None:
        """The training batches' device augmentation (None with ``photometric=cpu``)."""
        if not self._photometric_on_device():
            return None
        if "train" not in self.datasets:
            self.datasets["train"] = self.build_dataset("train")
        return DevicePhotometric(self.augment_config, self.datasets["train"].random.seed)

    def _limit(self, split: str) -> int | None:
        if isinstance(self.max_samples, Mapping):
            value = self.max_samples.get(split)
        else:
            value = self.max_samples
        return None if value is None else int(value)

    def split_file(self, split: str) -> str:
        """The split the dataset's files call ``split``: ``test`` is ``test_held_out`` for the
        synthetic set with ``test_styles=held_out``, every other split is itself."""
        test_split = self.spec.test_split
        if split == "test" and test_split is not None:
            return test_split(self.test_styles)
        return split

    def _reader(self, split: str, issues: IssueLog) -> Dataset:
        limit = self._limit(split)
        if split == "train" and self.stream is not None:
            from dotloc.data.stream import SyntheticStream  # the generator, on demand

            self._data_root()  # validation and test read the set's files: generate them first
            config = synthetic_config(self.synthetic)
            return SyntheticStream(config, self.stream, limit=limit)
        if split == "predict":
            if self.predict_path is None:
                raise ConfigError("data.predict_path: set it to a folder, glob or file of images")
            return ImageFolderDataset(self.predict_path, limit)
        spec = self.spec
        spec.check_fold(self.fold)
        options = ReadOptions(
            fold=self.fold,
            every_nth=self.train_every_nth if split == "train" else 1,
            frame_size=self.frame_size,
            on_size_mismatch=self.on_size_mismatch,
            on_error=self.on_error,
            max_samples=limit,
            issues=issues,
        )
        dataset = spec.read(self._data_root(), self.split_file(split), options)
        if isinstance(dataset, FrameDataset):
            dataset.cache = self.cache
        return dataset

    def _loader(self, split: str, shuffle: bool) -> DataLoader:
        if split not in self.datasets:  # used without a Trainer, or setup() skipped
            self.datasets[split] = self.build_dataset(split)
        dataset = self.datasets[split]
        batch_size = self.batch_size if split == "train" else self.eval_batch_size
        if self.num_workers > 0:
            # OpenCV's thread pool does not survive fork: workers forked after the main process
            # ran a parallel cv2 call hang in their first one. One cv2 thread here avoids it.
            cv2.setNumThreads(1)
        order: dict[str, Any] = {"shuffle": False}
        if shuffle:  # order and worker seeds from (seed, epoch) alone: resumed runs repeat them
            seed = dataset.random.seed
            stream = _stream_of(dataset)
            sampler = (
                EpochSampler(dataset, seed, self._fit_epoch())
                if stream is None
                else stream_sampler(
                    dataset, stream, seed, self._fit_epoch(), batch_size, self.num_workers
                )
            )
            order = {"sampler": sampler, "generator": torch.Generator().manual_seed(seed)}
        return DataLoader(
            dataset,
            batch_size=batch_size,
            **order,
            drop_last=split == "train" and self.drop_last and len(dataset) > batch_size,
            num_workers=self.num_workers,
            persistent_workers=self.num_workers > 0,
            prefetch_factor=self.prefetch_factor if self.num_workers > 0 else None,
            pin_memory=self.pin_memory,
            collate_fn=collate_samples,
            worker_init_fn=partial(init_worker, rank=self._rank()) if self.num_workers > 0 else None,
        )

    def _rank(self) -> int:
        trainer = getattr(self, "trainer", None)
        return 0 if trainer is None else int(trainer.global_rank)

    def _fit_epoch(self) -> int:
        """The training epoch about to run, 0 without a Trainer. A resumed run makes its first
        loader (and its workers start reading) before Lightning restores its loops, so the
        epoch restored by :meth:`load_state_dict` counts too."""
        trainer = getattr(self, "trainer", None)
        processed = 0 if trainer is None else int(trainer.fit_loop.epoch_progress.current.processed)
        return max(processed, self._resume_epoch)

    def state_dict(self) -> dict[str, Any]:
        """Saved in every checkpoint: the training epoch a run resumed from it starts with."""
        return {"train_epoch": self._fit_epoch()}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        """Restore :meth:`state_dict` (Lightning calls it before it makes the train loader)."""
        self._resume_epoch = int(state_dict.get("train_epoch", 0))

    def train_dataloader(self) -> DataLoader:
        """Shuffled, augmented training batches."""
        return self._loader("train", shuffle=True)

    def val_dataloader(self) -> DataLoader:
        """Validation batches, in order, with ``orig_points``."""
        return self._loader("val", shuffle=False)

    def test_dataloader(self) -> DataLoader:
        """Test batches, in order, with ``orig_points``."""
        return self._loader("test", shuffle=False)

    def predict_dataloader(self) -> DataLoader:
        """Batches of the images at ``predict_path`` (no labels)."""
        return self._loader("predict", shuffle=False)

    def on_after_batch_transfer(self, batch: Any, dataloader_idx: int) -> Any:
        """On the device: training batches get noise, colour and gamma
        (``augment.photometric=device``), then every uint8 batch is normalised."""
        image = batch.get("image") if isinstance(batch, dict) else None
        if image is None or image.dtype != torch.uint8:
            return batch
        image = image.contiguous()  # the workers stack in channels-last order (no transpose)
        trainer = getattr(self, "trainer", None)
        if trainer is not None and trainer.training and image.shape[0] > 0:
            photometric = self.device_photometric()
            if photometric is not None:
                epoch = self.datasets["train"].random.epoch
                image = photometric(
                    image, epoch, batch["index"].tolist(), batch.get("content_size")
                )
        batch["image"] = normalize_batch(image, self.mean, self.std)
        return batch

    def teardown(self, stage: str | None = None) -> None:
        """Report what was clipped or skipped (with ``on_error=skip``) so far in the stage's splits."""
        for split in _STAGE_SPLITS.get(stage, tuple(self.datasets)):
            if split in self.datasets:
                self.datasets[split].issues.report()

    def issue_counts(self) -> dict[str, dict[str, int]]:
        """Per split: points clipped, label files with clipped points, samples skipped so far."""
        return {split: dataset.issues.counts() for split, dataset in self.datasets.items()}


def _workers(value: int | str) -> int:
    """``data.num_workers`` checked: an integer >= 0, or ``auto``."""
    if value == "auto":
        return auto_workers()
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ConfigError(f"data.num_workers: an integer >= 0 or auto, got {value!r}")
    return value


def _test_styles(dataset: str, test_styles: str) -> str:
    """``data.test_styles`` checked: any of the synthetic set's, ``in_style`` for real sets."""
    test_split = get_dataset(dataset).test_split
    if test_split is not None:
        test_split(test_styles)  # raises a ConfigError naming the choices
    elif test_styles != "in_style":
        raise ConfigError(
            f"data.test_styles={test_styles!r}: style families exist in the synthetic set only; "
            f"{dataset} has one test split (leave data.test_styles at in_style)"
        )
    return test_styles


def _stream_options(dataset: str, stream: Mapping[str, Any] | None) -> Any:
    """``data.stream`` checked: None, or options of the synthetic set's stream."""
    if stream is None:
        return None
    if dataset != "synthetic":
        raise ConfigError(
            f"data.stream: fresh frames are rendered for the synthetic set only, not {dataset}; "
            "remove data.stream (or use data=synthetic_stream)"
        )
    from dotloc.data.stream import StreamOptions

    return StreamOptions.from_mapping(stream)


def synthetic_config(options: Mapping[str, Any]) -> Any:
    """The synthetic set's generator options (``data.synthetic``, without ``regenerate``) as a
    SyntheticConfig."""
    from dotloc.data.synthetic.config import SyntheticConfig

    return SyntheticConfig.from_mapping({k: v for k, v in options.items() if k != "regenerate"})


def _stream_of(dataset: Dataset) -> Any:
    """The SyntheticStream under a training dataset (through its mosaic), or None."""
    source = dataset
    while source is not None:
        if hasattr(source, "partner_pool"):
            return source
        source = getattr(source, "source", None)
    return None


def stream_sampler(
    dataset: Dataset, stream: Any, seed: int, epoch: int, batch_size: int, workers: int
) -> EpochSampler:
    """The training order of a stream (:class:`~dotloc.data.stream.StreamSampler`)."""
    from dotloc.data.stream import StreamSampler

    return StreamSampler(dataset, stream, seed, epoch, batch_size, workers)
