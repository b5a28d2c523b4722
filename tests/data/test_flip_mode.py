"""data.augment.flip_mode: independent flips, or the authors' A.Flip() (one of h / v / both)."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from dotloc.data.augment import AugmentConfig, build_augmentation, seed_augmentation
from dotloc.errors import ConfigError
from tests.conftest import CONF


def _flip_counts(mode: str, n: int = 400) -> dict[str, int]:
    """How often a marked corner pixel lands in each corner over ``n`` seeded draws."""
    cfg = AugmentConfig(flip_mode=mode, quarter_turn_p=0.0, rotate_p=0.0, noise_p=0.0, color_p=0.0,
                        gamma_p=0.0, crop_p=0.0)
    compose = build_augmentation(cfg, (8, 6))
    counts = {"none": 0, "h": 0, "v": 0, "both": 0}
    image = np.zeros((6, 8, 3), np.uint8)
    image[0, 0] = 255
    rng = np.random.default_rng(0)
    for _ in range(n):
        seed_augmentation(compose, rng)
        out = compose(image=image, keypoints=np.array([[0.5, 0.5]], np.float32))["image"][..., 0]
        y, x = np.unravel_index(int(out.argmax()), out.shape)
        counts[{(0, 0): "none", (0, 7): "h", (5, 0): "v", (5, 7): "both"}[(int(y), int(x))]] += 1
    return counts


def test_authors_mode_leaves_half_unflipped_and_never_mixes() -> None:
    authors = _flip_counts("authors")
    assert 0.42 < authors["none"] / 400 < 0.58  # p 0.5 of one of three flips
    assert all(0.1 < authors[k] / 400 < 0.24 for k in ("h", "v", "both"))  # 1/6 each
    independent = _flip_counts("independent")
    assert 0.17 < independent["none"] / 400 < 0.33  # 0.5 x 0.5


def test_bad_mode_and_paper_configs() -> None:
    with pytest.raises(ConfigError, match="flip_mode"):
        AugmentConfig(flip_mode="random")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for experiment in ("upcount_paper", "dronecrowd_paper"):
            cfg = compose("train", overrides=[f"experiment={experiment}"])
            assert cfg.data.augment.flip_mode == "authors" and cfg.data.augment.quarter_turn_p == 0.0
        quick = compose("train", overrides=["experiment=quickstart"])
        assert quick.data.augment.flip_mode == "independent"
