"""Randomness of the data pipeline as a function of (run seed, epoch, sample), never of history.

A training run killed and resumed at an epoch boundary must see the same samples, in the same
order, with the same augmentation as an uninterrupted run. Lightning restores weights,
optimiser, schedulers and loop counters, but not random generator states, and loader workers
(persistent ones above all) keep their own streams. So nothing here continues a stream:

- :class:`SampleRandom` gives sample ``index`` of epoch ``e`` the generator
  ``default_rng([seed, e, index, salt])``, where ``seed`` is ``torch.initial_seed()`` of the
  process that builds the dataset (after Lightning's ``seed_everything``). The epoch lives in
  shared memory, so loader workers, persistent or not, see :meth:`SampleRandom.set_epoch` of
  the main process. A sample's augmentation thus depends neither on the worker that reads it,
  nor on the number of workers or ranks, nor on what was read before.
- :class:`EpochSampler` shuffles with ``seed + epoch`` (a ``DistributedSampler``, one replica
  outside DDP, so Lightning keeps it under DDP too) and passes ``set_epoch`` on to the dataset.
- :func:`seed_epoch` re-seeds the main process's torch / numpy / random generators from
  ``(seed_everything's seed, epoch)`` at the start of every training epoch (dropout, drop path).
"""

from __future__ import annotations

import os
import random

import cv2
import numpy as np
import torch
from torch.utils.data import Dataset, DistributedSampler, get_worker_info


class SampleRandom:
    """Per-sample numpy generators, seeded from ``(seed, epoch, index, salt)``.

    Args:
        salt: tells apart the generators of different pipeline stages (mosaic, augmentation).
        seed: the run's seed; None: ``torch.initial_seed()`` of the building process.
    """

    def __init__(self, salt: int = 0, seed: int | None = None) -> None:
        self.salt = int(salt)
        self.seed = int(torch.initial_seed() if seed is None else seed)
        self._epoch = torch.zeros(1, dtype=torch.int64).share_memory_()
        self._single_cv2_thread = False

    @property
    def epoch(self) -> int:
        """The epoch the samples are drawn for."""
        return int(self._epoch[0])

    def set_epoch(self, epoch: int) -> None:
        """Draw the following samples for ``epoch`` (seen by loader workers too)."""
        self._epoch[0] = int(epoch)

    def generator(self, index: int) -> np.random.Generator:
        """The generator of sample ``index`` in the current epoch."""
        if not self._single_cv2_thread and get_worker_info() is not None:
            cv2.setNumThreads(1)  # one loader worker, one core: no oversubscription
            self._single_cv2_thread = True
        return np.random.default_rng([self.seed, self.epoch, int(index), self.salt])


class EpochSampler(DistributedSampler):
    """Training order: a permutation drawn from ``seed + epoch``, split over the DDP ranks.

    Outside DDP it is one replica's full permutation. :meth:`set_epoch` (called by Lightning
    before every epoch) also calls the dataset's ``set_epoch``, if it has one.

    Args:
        dataset: the training dataset.
        seed: shuffling seed (the dataset's run seed).
        epoch: the epoch of the first iteration: a resumed run's loader is made, and its
            workers start reading, before Lightning's first ``set_epoch``.
    """

    def __init__(self, dataset: Dataset, seed: int, epoch: int = 0) -> None:
        distributed = torch.distributed.is_available() and torch.distributed.is_initialized()
        replicas = torch.distributed.get_world_size() if distributed else 1
        rank = torch.distributed.get_rank() if distributed else 0
        super().__init__(
            dataset, num_replicas=replicas, rank=rank, shuffle=True, seed=int(seed) % 2**62
        )
        self.set_epoch(epoch)

    def set_epoch(self, epoch: int) -> None:
        """Shuffle for ``epoch``; tell the dataset too."""
        super().set_epoch(int(epoch))
        set_dataset_epoch = getattr(self.dataset, "set_epoch", None)
        if callable(set_dataset_epoch):
            set_dataset_epoch(int(epoch))


def seed_epoch(epoch: int) -> int | None:
    """Seed torch, numpy and random from ``(PL_GLOBAL_SEED, epoch)``; the seed used, or None
    (nothing done) when ``seed_everything`` was not called."""
    base = os.environ.get("PL_GLOBAL_SEED")
    if base is None:
        return None
    seed = int(np.random.SeedSequence([int(base), int(epoch)]).generate_state(1)[0])
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    return seed
