"""Fixtures of the eval tests: a tiny checkpoint, Hydra composition of conf/eval.yaml, the
script; the tiny synthetic set is the shared one (``tiny_data``, tests/conftest.py)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, open_dict

import dotloc
from dotloc.checkpoint import save_model_checkpoint
from tests.conftest import CONF, ROOT, TINY_SYNTHETIC


def synthetic_overrides(data_dir: Path) -> list[str]:
    """Overrides for the shared tiny synthetic set in ``data_dir`` (the ``tiny_data`` fixture)."""
    return [
        "data=synthetic",
        f"paths.data_dir={data_dir}",
        "data.num_workers=0",
        *[f"data.synthetic.{k}={v}" for k, v in TINY_SYNTHETIC.items()],
    ]


@pytest.fixture(scope="session")
def tiny_ckpt(tmp_path_factory) -> Path:
    """A randomly initialised ResNet-18 + Pixel Distill x4 dotloc checkpoint."""
    torch.manual_seed(0)
    model = dotloc.build_model("resnet18", stem="pd", factor=4)
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    save_model_checkpoint(
        path,
        model,
        {"mean": [0.4, 0.4, 0.4], "std": [0.2, 0.2, 0.2]},
        extra={"extraction": {"threshold": 0.05, "kernel": 3, "offset": 0.0, "refine": None}},
    )
    return path


def compose_eval(overrides: list[str], out_dir: Path) -> DictConfig:
    """conf/eval.yaml with ``overrides``, its output directory set to ``out_dir``."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("eval", overrides=["progress=false", *overrides])
    with open_dict(cfg):
        cfg.paths.output_dir = str(out_dir)
    return cfg


def run_eval_script(args: list[str], timeout: int = 300) -> subprocess.CompletedProcess:
    """``python src/eval.py args...`` with captured output."""
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / "eval.py"), "progress=false", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
