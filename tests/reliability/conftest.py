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

import dotloc.training.resolvers  # noqa: F401  (${dotloc.first:...} in the Hydra configs)

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"

#: 4 training frames (2 sequences x 2), 3 validation and 3 test frames (odd: DDP pads them),
#: all with people, 256 x 160 pixels.
SYNTHETIC = {
    "preset": "small",
    "image_size": [256, 160],
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 2,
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
    from dotloc.data.synthetic import ensure_synthetic

    data_dir = tmp_path_factory.mktemp("reliability_data")
    ensure_synthetic(data_dir / "synthetic", SYNTHETIC, workers=1, progress=False)
    return data_dir


@pytest.fixture
def one_thread():
    """Run an in-process training on one thread (see the module docstring)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def compose_train(overrides: list[str], run_dir: Path):
    """conf/train.yaml with ``overrides`` and paths.output_dir set to ``run_dir``."""
    from hydra import compose, initialize_config_dir
    from omegaconf import open_dict

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    with open_dict(cfg):
        cfg.paths.output_dir = str(run_dir)
    return cfg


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
    """Run ``python src/<name> args...`` to its end, output captured."""
    return subprocess.run(
        script(name, args),
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **ENV},
        check=False,
    )
