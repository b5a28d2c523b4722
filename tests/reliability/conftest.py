"""Reliability tests: a tiny synthetic set with odd val / test splits, and runs of src/train.py.

Every training here uses one CPU thread per process (``OMP_NUM_THREADS=1``): on this 2-core
machine two ranks (or a run and a killed run side by side) with two threads each oversubscribe
the cores and run many times slower. The thread count also changes float rounding, so runs
whose results are compared exactly all use the same setting.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from tests.conftest import CONF, ROOT, TINY_SYNTHETIC, compose_train, make_tiny_data, run_script

__all__ = ["CONF", "ROOT", "compose_train"]  # re-exported for the tests of this folder

#: The shared tiny set with 3 validation and 3 test frames (odd: DDP pads them) at 256 x 160:
#: 4 training frames (2 sequences x 2), all with people.
SYNTHETIC = {
    "preset": "small",
    **TINY_SYNTHETIC,
    "image_size": [256, 160],
    "eval_frames_per_sequence": 3,
    "seed": 5,
}
N_VAL = N_TEST = 3

#: One process, one thread; what every subprocess of these tests runs with.
ENV = {
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "WANDB_MODE": "offline",
    "HF_HUB_OFFLINE": "1",
}


def data_overrides(data_dir: Path) -> list[str]:
    """``data.*`` overrides for :data:`SYNTHETIC` in ``data_dir`` (src/train.py and src/eval.py)."""
    synthetic = [
        f"{'+' if key == 'image_size' else ''}data.synthetic.{key}={value}".replace(" ", "")
        for key, value in SYNTHETIC.items()
        if key != "preset"
    ]
    return [
        "data=synthetic",
        f"paths.data_dir={data_dir}",
        *synthetic,
        "data.image_size=[256,160]",
        "data.mask_size=[64,40]",
        "data.frame_size=[256,160]",
        "data.num_workers=0",
        "data.batch_size=1",
        "data.eval_batch_size=1",
    ]


def train_overrides(data_dir: Path, run_dir: Path, epochs: int = 2) -> list[str]:
    """A seconds-long CPU training on :data:`SYNTHETIC`: MiT-B0 (drop path: it draws random
    numbers while training) with a slim decoder, random initialisation, CSV logger only."""
    return [
        *data_overrides(data_dir),
        f"paths.log_dir={run_dir.parent / 'logs'}",
        "encoder=mit_b0",
        "encoder.weights=null",
        "model.decoder_channels=[32,16,16,8,8]",
        "logger=csv",
        "trainer.accelerator=cpu",
        "trainer.devices=1",
        f"trainer.max_epochs={epochs}",
        "trainer.log_every_n_steps=1",
        "trainer.enable_progress_bar=false",
        "trainer.enable_model_summary=false",
        "callbacks.progress_bar=null",
        "callbacks.prediction_samples=null",
        "callbacks.lap_plot=null",
    ]


@pytest.fixture(scope="session")
def reliability_data(tmp_path_factory) -> Path:
    """A data directory holding :data:`SYNTHETIC` (generated once per session)."""
    return make_tiny_data(tmp_path_factory.mktemp("reliability_data"), SYNTHETIC)


@pytest.fixture
def one_thread():
    """Run an in-process training on one thread (see the module docstring)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def script(name: str, args: list[str]) -> list[str]:
    """The command line of ``python src/<name> args...``."""
    return [sys.executable, str(ROOT / "src" / name), *args]


def start(name: str, args: list[str], log: Path) -> subprocess.Popen:
    """Start ``python src/<name> args...`` in the background, output into ``log``."""
    handle = open(log, "w")  # noqa: SIM115 - closed with the process by the caller's wait()
    return subprocess.Popen(
        script(name, args),
        cwd=ROOT,
        stdout=handle,
        stderr=subprocess.STDOUT,
        env={**os.environ, **ENV},
    )


def run(name: str, args: list[str], timeout: int = 300) -> subprocess.CompletedProcess:
    """Run ``python src/<name> args...`` to its end on one thread, output captured."""
    return run_script(name, args, timeout=timeout, env=ENV)
