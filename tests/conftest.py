"""Shared test settings and fixtures: CPU only, no network, few threads.

What several test folders use lives here once (import it as ``from tests.conftest import ...``):

- :class:`PeakModel`, the exact stand-in Dot network, with :func:`dot_image`,
  :func:`expected_points` and :func:`sorted_xy` to check what it finds;
- :func:`spread_dot_model`, a tiny real Dot network whose logits spread like a trained one's;
- :data:`TINY_SYNTHETIC`, :func:`tiny_overrides` and the ``tiny_data`` fixture: a tiny synthetic
  set and the overrides that make any training config a seconds-long CPU run on it;
- :func:`compose_train` and :func:`run_script`, for in-process and script runs;
- :func:`load_benchmark`, a script of ``benchmarks/`` imported as a module.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import torch
import torch.nn.functional as F
from hydra import compose, initialize_config_dir
from omegaconf import DictConfig, open_dict
from torch import nn

import dotloc
from dotloc.training.resolvers import register_resolvers

os.environ.setdefault("WANDB_MODE", "offline")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
torch.set_num_threads(2)
register_resolvers()  # ${dotloc.first:...} and friends in the Hydra configs

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"

#: Normalisation statistics of the tiny real networks (not the identity, so it is exercised).
NORMALIZATION = {"mean": [0.4, 0.45, 0.5], "std": [0.25, 0.2, 0.22]}

#: A tiny synthetic set (the generator's own options, as data.synthetic.* overrides).
TINY_SYNTHETIC = {
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 2,
    "eval_frames_per_sequence": 2,
    "seed": 3,
}

#: The smallest synthetic set: one sequence of one frame per split (manifest and lock tests).
ONE_FRAME_SYNTHETIC = {
    "n_train_sequences": 1,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 1,
    "eval_frames_per_sequence": 1,
}


@pytest.fixture(autouse=True)
def _seed() -> None:
    torch.manual_seed(0)


# --- the stand-in model ---------------------------------------------------------------------


class PeakModel(nn.Module):
    """A stand-in Dot network: logits high exactly in the mask cells that hold a bright pixel.

    It max-pools the first input channel by ``factor`` (ceil, as DotNet pads: ceil(H/f) cells),
    so a white pixel at (x, y) becomes the point (x // f * f, y // f * f) with offset 0;
    background is -10. Being local, it finds the same points in a tile as in the whole frame,
    which makes merges checkable exactly. With ``padding_peak`` it also fires in the
    bottom-right cell of every input (in the padding of a padded frame). ``calls`` records the
    shape of every input, ``batches`` their batch sizes.
    """

    def __init__(self, factor: int = 4, padding_peak: bool = False) -> None:
        super().__init__()
        self.factor = factor
        self.readout = "sigmoid"
        self.padding_peak = padding_peak
        self.register_buffer("mean", torch.zeros(3))
        self.register_buffer("std", torch.ones(3))
        self.calls: list[tuple[int, ...]] = []

    @property
    def batches(self) -> list[int]:
        """The batch size of every forward call, in order."""
        return [shape[0] for shape in self.calls]

    def normalize(self, images: torch.Tensor) -> torch.Tensor:
        x = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return (x - self.mean.view(1, -1, 1, 1)) / self.std.view(1, -1, 1, 1)

    def forward(self, x: torch.Tensor) -> list[torch.Tensor]:
        self.calls.append(tuple(x.shape))
        logits = 20.0 * F.max_pool2d(x[:, :1], self.factor, ceil_mode=True) - 10.0
        if self.padding_peak:
            logits[..., -1, -1] = 10.0
        return [logits]


def dot_image(width: int, height: int, dots: Sequence[tuple[int, int]], size: int = 1) -> np.ndarray:
    """A black RGB uint8 frame with a white ``size`` x ``size`` block whose top-left is each (x, y)."""
    image = np.zeros((height, width, 3), np.uint8)
    for x, y in dots:
        image[y : y + size, x : x + size] = 255
    return image


def expected_points(
    dots: Sequence[tuple[int, int]], factor: int = 4, scale: float = 1.0
) -> np.ndarray:
    """Where :class:`PeakModel` puts the dots (after resizing by ``scale``), sorted by x, y."""
    pts = [
        ((x * scale) // factor * factor / scale, (y * scale) // factor * factor / scale)
        for x, y in dots
    ]
    return sorted_xy(np.array(pts, np.float64).reshape(-1, 2))


def sorted_xy(points) -> np.ndarray:
    """x, y columns of ``points`` in lexicographic order, for order-free comparison."""
    arr = np.asarray(points, np.float64)
    if arr.size == 0:
        return np.zeros((0, 2))
    xy = arr.reshape(len(arr), -1)[:, :2]
    return xy[np.lexsort((xy[:, 1], xy[:, 0]))]


@pytest.fixture
def peak_model() -> PeakModel:
    """A fresh :class:`PeakModel` with f = 4, in eval mode."""
    return PeakModel(factor=4).eval()


def spread_dot_model(encoder: str = "resnet18", stem: str = "pd", factor: int = 4) -> nn.Module:
    """A random tiny Dot network (:data:`NORMALIZATION`) whose logits spread like a trained one's.

    At random init the logits are nearly flat (std ~1e-4), so peaks would hinge on ties; the
    main head is scaled so they spread with std ~2 on noise.
    """
    torch.manual_seed(0)
    model = dotloc.build_model(encoder, stem=stem, factor=factor).eval()
    model.set_normalization(NORMALIZATION["mean"], NORMALIZATION["std"])
    head = model.segmentation_head[0][0]
    with torch.no_grad():
        probe = model(torch.randn(2, 3, 128, 128, generator=torch.Generator().manual_seed(0)))[0]
        head.weight *= 2.0 / float(probe.std())
    return model


# --- the tiny synthetic set -----------------------------------------------------------------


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


def make_tiny_data(data_dir: Path, options: Mapping[str, object] | None = None) -> Path:
    """Generate :data:`TINY_SYNTHETIC` (updated with ``options``) into ``data_dir/synthetic``."""
    from dotloc.data.synthetic import ensure_synthetic  # heavy (renderer): only when a set is made

    config = {"preset": "small", **TINY_SYNTHETIC, **(options or {})}
    ensure_synthetic(data_dir / "synthetic", config, workers=1, progress=False)
    return data_dir


@pytest.fixture(scope="session")
def tiny_data(tmp_path_factory) -> Path:
    """Data directory holding the tiny synthetic set (generated once per session)."""
    return make_tiny_data(tmp_path_factory.mktemp("data"))


def compose_train(overrides: list[str], run_dir: Path, config: str = "train") -> DictConfig:
    """conf/<config>.yaml with ``overrides``, paths.output_dir set to ``run_dir``."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config, overrides=overrides)
    with open_dict(cfg):
        cfg.paths.output_dir = str(run_dir)
    return cfg


def run_script(
    script: str, args: list[str], cwd: Path = ROOT, timeout: int = 600, env=None
) -> subprocess.CompletedProcess:
    """Run ``python src/<script> args...``; return the completed process (output captured)."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / script), *args],
        check=False, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=full_env,
    )


def load_benchmark(name: str) -> ModuleType:
    """``benchmarks/<name>.py`` imported as a module (benchmarks are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
