"""Tiny training runs: a small synthetic set made once per session, CPU, a step or two each."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

import dotloc.training.resolvers  # noqa: F401

ROOT = Path(__file__).resolve().parents[2]
CONF = ROOT / "conf"

#: A tiny synthetic set (the generator's own options, as data.synthetic.* overrides).
TINY_SYNTHETIC = {
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 2,
    "eval_frames_per_sequence": 2,
    "seed": 3,
}


def tiny_overrides(data_dir: Path, run_dir: Path) -> list[str]:
    """Overrides that make any training config a seconds-long CPU run on the tiny set."""
    synthetic = [f"data.synthetic.{k}={v}" for k, v in TINY_SYNTHETIC.items()]
    return [
        "data=synthetic",
        f"paths.data_dir={data_dir}",
        f"paths.log_dir={run_dir.parent / 'logs'}",
        "data.num_workers=0",
        "data.batch_size=2",
        "encoder.weights=null",
        "logger=csv",
        "trainer.accelerator=cpu",
        "trainer.devices=1",
        "callbacks.progress_bar=null",
        *synthetic,
    ]


@pytest.fixture(scope="session")
def tiny_data(tmp_path_factory) -> Path:
    """Data directory holding the tiny synthetic set (generated once)."""
    from dotloc.data.synthetic import ensure_synthetic

    data_dir = tmp_path_factory.mktemp("data")
    ensure_synthetic(data_dir / "synthetic", {"preset": "small", **TINY_SYNTHETIC}, workers=1, progress=False)
    return data_dir


def compose_train(overrides: list[str], run_dir: Path) -> DictConfig:
    """The train config for ``overrides``, with paths.output_dir set to ``run_dir``."""
    from omegaconf import open_dict

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=overrides)
    with open_dict(cfg):
        cfg.paths.output_dir = str(run_dir)
    return cfg


def run_script(script: str, args: list[str], cwd: Path = ROOT, timeout: int = 600, env=None) -> subprocess.CompletedProcess:
    """Run ``python src/<script> args...``; return the completed process (output captured)."""
    import os

    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / script), *args],
        check=False, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=full_env,
    )
