"""Fixtures of the inference tests: an exact "peak" model and a tiny real Dot network."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from dot_helpers import PeakModel
from torch import nn

import dotloc
from dotloc.checkpoint import save_model_checkpoint

NORMALIZATION = {"mean": [0.4, 0.45, 0.5], "std": [0.25, 0.2, 0.22]}


@pytest.fixture
def peak_model() -> PeakModel:
    return PeakModel(factor=4).eval()


@pytest.fixture(scope="session")
def tiny_model() -> nn.Module:
    torch.manual_seed(0)
    model = dotloc.build_model("resnet18", stem="pd", factor=4).eval()
    model.set_normalization(NORMALIZATION["mean"], NORMALIZATION["std"])
    # At random init the logits are nearly flat (std ~1e-4), so peaks would hinge on ties;
    # scale the main head so they spread like a trained model's (std ~2).
    head = model.segmentation_head[0][0]
    with torch.no_grad():
        probe = model(torch.randn(2, 3, 128, 128, generator=torch.Generator().manual_seed(0)))[0]
        head.weight *= 2.0 / float(probe.std())
    return model


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory: pytest.TempPathFactory, tiny_model: nn.Module) -> Path:
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    save_model_checkpoint(
        path, tiny_model, NORMALIZATION, extra={"data": {"image_size": [192, 128]}}
    )
    return path
