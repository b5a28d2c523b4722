"""Augmentation keeps every point on what it marks; its config is checked; its seeding is sound."""

from __future__ import annotations

import albumentations as A
import numpy as np
import pytest
import torch

from dotloc.data.augment import (
    AugmentConfig,
    QuarterTurn,
    augment,
    build_augmentation,
    seed_augmentation,
)
from dotloc.errors import ConfigError

GEOMETRY_ONLY = {"noise_p": 0.0, "color_p": 0.0, "gamma_p": 0.0}


def dotted(width: int, height: int, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Black image with n bright 3x3 dots at least 8 px apart; their centres as points."""
    rng = np.random.default_rng(seed)
    image = np.zeros((height, width, 3), dtype=np.uint8)
    points: list[tuple[int, int]] = []
    while len(points) < n:
        x, y = int(rng.integers(2, width - 2)), int(rng.integers(2, height - 2))
        if all(abs(x - a) >= 8 or abs(y - b) >= 8 for a, b in points):
            points.append((x, y))
            image[y - 1 : y + 2, x - 1 : x + 2] = 255
    return image, np.array(points, dtype=np.float32)


def brightness_at(image: np.ndarray, points: np.ndarray) -> np.ndarray:
    gray = image.mean(axis=2)
    cols = np.clip(np.rint(points[:, 0]).astype(int), 0, image.shape[1] - 1)
    rows = np.clip(np.rint(points[:, 1]).astype(int), 0, image.shape[0] - 1)
    return gray[rows, cols]


@pytest.mark.parametrize(
    "transform",
    [A.HorizontalFlip(p=1), A.VerticalFlip(p=1), QuarterTurn(p=1)],
    ids=["hflip", "vflip", "quarter_turn"],
)
def test_exact_geometry_keeps_points_on_dots(transform) -> None:
    image, points = dotted(96, 64, 12, seed=1)
    compose = A.Compose([transform], keypoint_params=A.KeypointParams(format="xy"))
    for seed in range(6):
        seed_augmentation(compose, np.random.default_rng(seed))
        out, kept = augment(compose, image, points)
        assert out.shape == image.shape
        assert len(kept) >= 1
        assert (brightness_at(out, kept) == 255).all()
        # every dot that is still in the picture has its point: as many points as dots
        n_dots = int((out[..., 0] == 255).sum()) // 9
        assert len(kept) >= n_dots - 2  # dots cut by the quarter-turn crop may be partial


def test_geometric_pipeline_keeps_points_on_dots() -> None:
    config = AugmentConfig(**GEOMETRY_ONLY, rotate_p=1.0, crop_p=0.5, quarter_turn_p=0.5)
    compose = build_augmentation(config, (128, 72))
    image, points = dotted(128, 72, 15, seed=2)
    seed_augmentation(compose, np.random.default_rng(0))
    for _ in range(30):
        out, kept = augment(compose, image, points)
        assert out.shape == (72, 128, 3) and kept.dtype == np.float32
        # inside the picture: pixel 127 spans x in [127, 128)
        assert (kept >= 0).all() and (kept[:, 0] < 128).all() and (kept[:, 1] < 72).all()
        assert (brightness_at(out, kept) > 100).all()


def test_full_default_pipeline_points_stay_brightest() -> None:
    compose = build_augmentation(AugmentConfig(), (128, 72))
    image, points = dotted(128, 72, 15, seed=3)
    seed_augmentation(compose, np.random.default_rng(1))
    for _ in range(30):
        out, kept = augment(compose, image, points)
        if not len(kept):
            continue
        gray = out.mean(axis=2)
        background = np.median(gray)
        assert (brightness_at(out, kept) > background + 0.5 * (gray.max() - background)).all()


def test_seeding_is_reproducible_and_flips_are_independent() -> None:
    image, points = dotted(64, 48, 6, seed=4)
    compose = A.Compose(
        [A.HorizontalFlip(p=0.5), A.VerticalFlip(p=0.5)],
        keypoint_params=A.KeypointParams(format="xy"),
    )

    def run(seed: int) -> list[tuple[bool, bool]]:
        seed_augmentation(compose, np.random.default_rng(seed))
        outcomes = []
        for _ in range(200):
            _, kept = augment(compose, image, points)
            outcomes.append((bool(kept[0, 0] != points[0, 0]), bool(kept[0, 1] != points[0, 1])))
        return outcomes

    first = run(7)
    assert first == run(7)
    agree = sum(h == v for h, v in first)
    assert 60 < agree < 140  # independent flips agree about half of the time


def test_config_validation() -> None:
    assert AugmentConfig.from_mapping({"hflip_p": 1, "crop_scale": [0.6, 0.9]}).crop_scale == (
        0.6,
        0.9,
    )
    with pytest.raises(ConfigError, match=r"unknown option\(s\) \['hflip'\]"):
        AugmentConfig.from_mapping({"hflip": 0.5})
    with pytest.raises(ConfigError, match=r"data.augment.rotate_p: a probability"):
        AugmentConfig(rotate_p=1.5)
    with pytest.raises(ConfigError, match=r"data.augment.gamma_limit: must be a range"):
        AugmentConfig(gamma_limit=(220, 40))
    assert build_augmentation(AugmentConfig(enabled=False), (64, 48)) is None


def test_empty_points_pass_through() -> None:
    compose = build_augmentation(AugmentConfig(), (64, 48))
    out, kept = augment(compose, np.zeros((48, 64, 3), np.uint8), np.zeros((0, 2), np.float32))
    assert out.shape == (48, 64, 3) and kept.shape == (0, 2)


def test_train_crop_gives_native_resolution_tiles(tmp_path) -> None:
    """A sliding-window model trains on random crops of the frame at its own scale."""
    from dotloc.data import DotDataModule
    from tests.data.trees import write_upcount

    pts = [[[10.0, 10.0], [100.0, 60.0], [200.0, 100.0]]] * 2
    root = write_upcount(tmp_path / "up", {"train": {"0001": pts}, "val": {"0002": pts}}, size=(256, 128))
    dm = DotDataModule("upcount", root, image_size=[256, 128], mask_size=[256, 128], frame_size=[256, 128],
                       num_workers=0, batch_size=2, train_crop=[64, 32], mosaic={"p": 0.0})
    dm.setup("fit")
    batch = next(iter(dm.train_dataloader()))
    assert batch["image"].shape[-2:] == (32, 64)
    for pts_ in batch["points"]:
        assert ((pts_ >= 0) & (pts_ < torch.tensor([64.0, 32.0]))).all()
    val = next(iter(dm.val_dataloader()))
    assert val["image"].shape[-2:] == (128, 256)


@pytest.mark.parametrize("shape", [(24, 40), (40, 24), (30, 30)], ids=["landscape", "portrait", "square"])
def test_quarter_turn_pixels_match_turning_the_whole_frame(shape: tuple[int, int]) -> None:
    """QuarterTurn turns only the part it keeps; the pixels are those of np.rot90 of the whole
    frame, cropped and padded at the drawn offsets."""
    height, width = shape
    image = np.random.default_rng(0).integers(0, 256, (height, width, 3), dtype=np.uint8)
    turn = QuarterTurn(p=1.0)
    for factor in (1, 3):
        for seed in range(6):
            rng = np.random.default_rng(seed)
            x = int(rng.integers(0, max(0, height - width) + 1))
            y = int(rng.integers(0, max(0, width - height) + 1))
            px = int(rng.integers(0, max(0, width - height) + 1))
            py = int(rng.integers(0, max(0, height - width) + 1))
            params = {"factor": factor, "crop_x": x, "crop_y": y, "pad_x": px, "pad_y": py}
            expected = np.zeros_like(image)
            kept = np.rot90(image, factor)[y : y + height, x : x + width]
            expected[py : py + kept.shape[0], px : px + kept.shape[1]] = kept
            assert np.array_equal(turn.apply(image, **params), expected)
