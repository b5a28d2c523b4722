"""Fixtures of the predict tests: a tiny checkpoint, a synthetic video on known tracks."""

from __future__ import annotations

from pathlib import Path

import pytest

from dotloc.checkpoint import save_model_checkpoint
from dotloc.data.synthetic import render_video, write_video
from tests.conftest import NORMALIZATION, spread_dot_model

CKPT_THRESHOLD = 0.6


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A random resnet18 / PD / f=4 checkpoint whose logits spread like a trained model's."""
    model = spread_dot_model()
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    save_model_checkpoint(
        path, model, NORMALIZATION, extra={"extraction": {"threshold": CKPT_THRESHOLD}}
    )
    return path


@pytest.fixture(scope="session")
def crossing_video(tmp_path_factory: pytest.TempPathFactory):
    """(SyntheticVideo, its mp4 path): 24 frames at 512 x 288, 6 people crossing the line."""
    video = render_video(n_frames=24, n_crossing=6, n_background=4, seed=3)
    mp4, _, _ = write_video(video, tmp_path_factory.mktemp("video") / "crossing.mp4")
    return video, mp4
