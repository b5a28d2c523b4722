"""Where tracking ground truth comes from: a MOTChallenge folder or a dataset root."""

from __future__ import annotations

import os
from pathlib import Path

from dotloc.data.registry import DATASETS, get_dataset
from dotloc.errors import ConfigError, DataError
from dotloc.tracking.dronecrowd import read_dronecrowd_root
from dotloc.tracking.mot import TrackSet, list_sequences, read_gt_root

__all__ = ["DATASETS", "load_ground_truth", "mot_root_of"]


def _split_list(root: Path, split: str | None) -> list[str] | None:
    if split is None:
        return None
    path = root / f"{split}.txt"
    if not path.is_file():
        return None
    return [ln.strip() for ln in path.read_text().splitlines() if ln.strip()]


def mot_root_of(dataset: str, root: str | os.PathLike, split: str | None = "test") -> Path:
    """The MOTChallenge folder of a dataset root.

    ``upcount`` (UP-COUNT-TRACK) and ``synthetic`` flights: the first of ``<root>/tracking/
    <split>``, ``<root>/MOT17-<split>`` (the uav-dot-track layout), ``<root>/<split>`` and
    ``<root>`` that holds ``<seq>/gt/gt.txt`` folders.
    """
    root = Path(root)
    candidates = [root / "tracking" / str(split), root / f"MOT17-{split}", root / str(split), root]
    for c in candidates if split is not None else [root]:
        if c.is_dir() and any((p / "gt" / "gt.txt").is_file() for p in c.iterdir()):
            return c
    raise DataError(
        f"{dataset} tracking ground truth not found under {root}: looked for <seq>/gt/gt.txt in "
        + ", ".join(str(c) for c in candidates)
        + ". Pass gt=<folder of <seq>/gt/gt.txt> instead, or set data.root."
    )


def load_ground_truth(
    gt: str | os.PathLike | None,
    dataset: str | None = None,
    root: str | os.PathLike | None = None,
    split: str | None = "test",
    sequences: list[str] | None = None,
) -> list[TrackSet]:
    """GT tracks from ``gt`` (a MOTChallenge folder) or from a dataset root."""
    if gt is not None:
        if dataset is not None:
            raise ConfigError("give either gt=<folder> or data=<dataset>, not both.")
        return read_gt_root(gt, sequences)
    if dataset is None or root is None:
        raise ConfigError(
            "no ground truth: give gt=<folder of <seq>/gt/gt.txt> or data=<dataset> data.root=..."
        )
    tracking = get_dataset(dataset).tracking if dataset in DATASETS else None
    if tracking is None:
        having = tuple(name for name in DATASETS if get_dataset(name).tracking)
        raise ConfigError(
            f"tracking ground truth of dataset {dataset!r} unknown; use {having}, or give "
            "gt=<folder of <seq>/gt/gt.txt>."
        )
    root = Path(root)
    if tracking == "dronecrowd":
        folder = root / f"{split}_data" if split and (root / f"{split}_data").is_dir() else root
        return read_dronecrowd_root(folder, sequences)
    mot = mot_root_of(dataset, root, split)
    if sequences is None:
        listed = _split_list(root, split)
        if listed is not None:
            present = set(list_sequences(mot))
            sequences = [s for s in listed if s in present]
            if not sequences:
                raise DataError(f"{mot}: none of the {split}.txt sequences has gt/gt.txt.")
    return read_gt_root(mot, sequences)
