"""Composing conf/predict.yaml as the script would, for in-process runs."""

from __future__ import annotations

from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import DictConfig

CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


def predict_config(*overrides: str) -> DictConfig:
    """conf/predict.yaml with command-line style ``overrides``."""
    with initialize_config_dir(str(CONF_DIR), version_base="1.3"):
        return compose("predict", overrides=list(overrides))
