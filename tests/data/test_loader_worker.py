"""Loader worker start: Lightning's seeding kept, freed memory kept in the heap on glibc."""

from __future__ import annotations

import platform

import numpy as np
import pytest
import torch
from lightning.fabric.utilities.seed import pl_worker_init_function

from dotloc.data import loader_worker
from dotloc.data.loader_worker import init_worker, keep_freed_memory


def test_keep_freed_memory_on_glibc_only(monkeypatch: pytest.MonkeyPatch) -> None:
    on_glibc = platform.system() == "Linux" and platform.libc_ver()[0] == "glibc"
    assert keep_freed_memory() is on_glibc
    monkeypatch.setattr(loader_worker.platform, "libc_ver", lambda: ("musl", "1.2"))
    assert keep_freed_memory() is False


def test_init_worker_seeds_as_lightning_does(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PL_SEED_WORKERS", "1")
    torch.manual_seed(11)
    pl_worker_init_function(1, rank=2)
    expected = np.random.random(3)
    torch.manual_seed(11)
    init_worker(1, rank=2)
    assert np.array_equal(np.random.random(3), expected)
    monkeypatch.setenv("PL_SEED_WORKERS", "0")  # seed_everything(workers=False): no seeding
    np.random.seed(0)
    init_worker(1, rank=2)
    assert np.array_equal(np.random.random(3), np.random.RandomState(0).random_sample(3))
