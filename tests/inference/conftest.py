"""Fixtures of the inference tests: a tiny real Dot network and its checkpoint.

The stand-in ``peak_model`` and the dot helpers are the shared ones of tests/conftest.py.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from torch import nn

from dotloc.checkpoint import save_model_checkpoint
from tests.conftest import NORMALIZATION, spread_dot_model


@pytest.fixture(scope="session")
def tiny_model() -> nn.Module:
    """A random resnet18 / PD / f = 4 network whose logits spread like a trained model's."""
    return spread_dot_model()


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory: pytest.TempPathFactory, tiny_model: nn.Module) -> Path:
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    save_model_checkpoint(
        path, tiny_model, NORMALIZATION, extra={"data": {"image_size": [192, 128]}}
    )
    return path
