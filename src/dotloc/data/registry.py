"""The datasets dotloc reads, by name: the one place that knows their layouts.

Each :class:`DatasetSpec` says how to read one layout: its splits, the image reader, the
labels-only reader (ground truth per frame without decoding images, what evaluation scores
against), its frame-name parser, normalisation statistics and messages. The data module,
evaluation (:mod:`dotloc.evaluation.ground_truth`, :mod:`dotloc.evaluation.prediction_files`)
and tracking read the specs here; adding a dataset is a reader module in ``data/``, one
:func:`register` call below and a ``conf/data/<name>.yaml`` (docs/datasets.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from torch.utils.data import Dataset

from dotloc.data import dronecrowd, points_csv, upcount
from dotloc.data.frames import FrameLabels
from dotloc.data.split_dataset import ReadOptions
from dotloc.data.stats import DATASET_STATS, IMAGENET_STATS, Stats
from dotloc.errors import ConfigError, DataError


@dataclass(frozen=True)
class DatasetSpec:
    """One dataset layout.

    Attributes:
        name: the ``data.dataset`` value; ``title``: its name in messages.
        splits: the split names its files may hold.
        read: (root, split, options) -> the split's raw samples (a
            :class:`~dotloc.data.frames.FrameDataset`).
        labels: (root, split, fold) -> the split's :class:`FrameLabels`, no image read.
        missing_root: root -> what to tell a user whose root does not exist.
        split_source: (root, split, fold) -> where a split's frames come from, for messages.
        parse_stem: image stem -> (sequence, frame), raising ValueError (None: names say
            nothing; the labels-only reader gives them).
        stats: (mean, std) of RGB in 0..1, or ``stats_of`` (root -> them) for a set that
            stores its own.
        prepare: (root, options) -> the root to read, e.g. generating the synthetic set.
        test_split: ``data.test_styles`` -> the split file of the test split (raising a
            ConfigError for an unknown style), for a set with several; None: one test split.
        folds: how many folds ``data.fold`` may pick (0: none).
        tracking: the layout of its tracking ground truth (``mot``, ``dronecrowd``) or None.
    """

    name: str
    title: str
    splits: tuple[str, ...]
    read: Callable[[Path, str, ReadOptions], Dataset]
    labels: Callable[[Path, str, int | None], list[FrameLabels]]
    missing_root: Callable[[Path], str]
    split_source: Callable[[Path, str, int | None], str]
    parse_stem: Callable[[str], tuple[str, int]] | None = None
    stats: Stats | None = None
    stats_of: Callable[[Path], Stats] | None = None
    prepare: Callable[[Path, Mapping[str, Any]], Path] | None = None
    test_split: Callable[[str], str] | None = None
    folds: int = 0
    tracking: str | None = None

    def check_fold(self, fold: int | None) -> None:
        """Refuse a fold for a dataset without folds."""
        if fold not in (None, -1) and not self.folds:
            having = " and ".join(s.title for s in _REGISTRY.values() if s.folds)
            raise ConfigError(f"data.fold: folds exist for {having} only, not {self.name}")

    def normalization(self, root: Path) -> Stats:
        """The dataset's (mean, std), from the table or from the set at ``root``."""
        if self.stats_of is not None:
            return self.stats_of(root)
        if self.stats is None:
            raise ConfigError(f"data.mean and data.std: {self.name} has no statistics; set both")
        return self.stats


_REGISTRY: dict[str, DatasetSpec] = {}


def register(spec: DatasetSpec) -> DatasetSpec:
    """Add a dataset (its name must be new); returns it."""
    if spec.name in _REGISTRY:
        raise ValueError(f"dataset {spec.name!r} is registered already")
    _REGISTRY[spec.name] = spec
    return spec


def get_dataset(name: str) -> DatasetSpec:
    """The spec of dataset ``name``.

    Raises:
        ConfigError: unknown name, listing the known ones.
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ConfigError(
            f"data.dataset: unknown dataset {name!r}; choose one of {dataset_names()}"
        ) from None


def dataset_names() -> tuple[str, ...]:
    """The registered dataset names, in registration order."""
    return tuple(_REGISTRY)


def read_split_labels(name: str, root: str | Path, split: str, fold: int | None = None) -> list[FrameLabels]:
    """Labels-only mode: the frames of ``split`` of dataset ``name`` at ``root``, with their
    points as labelled (not clipped), without decoding any image.

    Raises:
        ConfigError: unknown dataset or split, or a fold for a dataset without folds.
        DataError: the root or a label file is missing or malformed (the message names it).
    """
    spec = get_dataset(name)
    if split not in spec.splits:
        raise ConfigError(f"split={split!r}: choose one of {spec.splits}")
    spec.check_fold(fold)
    root = Path(root).expanduser()
    if not root.is_dir():
        raise DataError(spec.missing_root(root))
    return spec.labels(root, split, fold)


def parse_frame_name(stem: str) -> tuple[str, int]:
    """(sequence, frame) of an image stem, by the first layout whose names it follows:
    UP-COUNT ``0007__0012__61.5`` -> ("0007", 12), DroneCrowd ``img011042`` -> ("011", 42).

    Raises:
        DataError: no layout's names; the message lists the patterns.
    """
    for spec in _REGISTRY.values():
        if spec.parse_stem is None:
            continue
        try:
            return spec.parse_stem(stem)
        except ValueError:
            continue
    raise DataError(
        f"Cannot tell sequence and frame from the image name {stem!r}; expected "
        "'<seq>__<frame>__<altitude>' (UP-COUNT) or 'img<SSS><FFF>' (DroneCrowd), "
        "or pass parse_name=... to say how."
    )


# ---- the layouts -------------------------------------------------------------------------


def _split_file(root: Path, split: str, fold: int | None) -> str:
    return str(root / f"{split}.txt")


def _synthetic_missing(root: Path) -> str:
    return (
        f"Synthetic set not found at {root}. Generate it with "
        f"`python src/make_synthetic.py --root {root}` (or any run with data=synthetic), or "
        f"point data.root at the folder holding it."
    )


def _synthetic_stats(root: Path) -> Stats:
    # imported here for speed: the generator's modules load only for the synthetic set
    from dotloc.data.synthetic import read_stats

    mean, std = read_stats(root)
    return tuple(map(float, mean)), tuple(map(float, std))


def _synthetic_prepare(root: Path, options: Mapping[str, Any]) -> Path:
    # imported here for speed: the generator's modules load only for the synthetic set
    from dotloc.data.synthetic import ensure_synthetic

    return Path(ensure_synthetic(root, dict(options)))


def _synthetic_test_split(test_styles: str) -> str:
    # imported here for speed: the generator's modules load only for the synthetic set
    from dotloc.data.synthetic import split_for_test_styles

    return split_for_test_styles(test_styles)


def _upcount_layout(name: str, title: str, **spec: Any) -> DatasetSpec:
    """A dataset written in UP-COUNT's layout (UP-COUNT itself, the synthetic set): its
    splits, readers, frame names and tracking layout; ``spec`` holds the rest."""
    return DatasetSpec(
        name=name,
        title=title,
        splits=upcount.SPLITS + upcount.EXTRA_SPLITS,
        read=partial(upcount.UpCountDataset, name=name),
        labels=lambda root, split, fold: upcount.upcount_labels(root, split, name),
        split_source=_split_file,
        parse_stem=upcount.parse_stem,
        tracking="mot",
        **spec,
    )


register(
    _upcount_layout(
        "upcount",
        "UP-COUNT",
        missing_root=upcount.missing_root_message,
        stats=DATASET_STATS["upcount"],
    )
)
register(
    DatasetSpec(
        name="dronecrowd",
        title="DroneCrowd",
        splits=dronecrowd.SPLITS,
        read=dronecrowd.DroneCrowdDataset,
        labels=dronecrowd.dronecrowd_labels,
        missing_root=dronecrowd.missing_root_message,
        split_source=lambda root, split, fold: f"DroneCrowd at {root} (data.fold={fold})",
        parse_stem=dronecrowd.parse_stem,
        stats=DATASET_STATS["dronecrowd"],
        folds=dronecrowd.N_FOLDS,
        tracking="dronecrowd",
    )
)
register(
    _upcount_layout(
        "synthetic",
        "the synthetic set",
        missing_root=_synthetic_missing,
        stats_of=_synthetic_stats,
        prepare=_synthetic_prepare,
        test_split=_synthetic_test_split,
    )
)
register(
    DatasetSpec(
        name="points_csv",
        title="points_csv",
        splits=points_csv.SPLITS,
        read=points_csv.PointsCsvDataset,
        labels=lambda root, split, fold: points_csv.points_csv_labels(root, split),
        missing_root=points_csv.missing_root_message,
        split_source=lambda root, split, fold: (
            f"{root / points_csv.CSV_NAME}, rows of split {split}"
        ),
        stats=IMAGENET_STATS,
    )
)

#: The dataset names (``data.dataset``), built-in ones first.
DATASETS = dataset_names()
