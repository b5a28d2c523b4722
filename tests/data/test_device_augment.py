"""Photometric augmentation on the device matches albumentations' transforms it replaces.

Two kinds of check, on CPU tensors (the same code runs on a GPU):

- with the same parameters, each tensor transform gives albumentations' output within a grey
  level or two (hue: a few levels, OpenCV quantises hue to 2 degrees on uint8);
- over 200 draws on a small image, the per-sample statistic a transform changes (mean
  brightness, contrast, channel offsets, noise std) has the same distribution as with
  albumentations: a two-sample Kolmogorov-Smirnov test must not reject at the 0.1 % level
  (p > 0.001), and the medians agree within 0.3 of the pooled interquartile range (about three
  standard errors of a difference of medians at 200 draws each).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import albumentations as A
import cv2
import numpy as np
import pytest
import torch
from albumentations.augmentations.pixel import functional as fpixel
from scipy.stats import ks_2samp

from dotloc.data import DotDataModule
from dotloc.data.augment import AugmentConfig, photometric_transforms, seed_augmentation
from dotloc.data.device_augment import (
    DevicePhotometric,
    SampleDraw,
    color_jitter,
    draw_sample,
    gamma_lut,
    rgb_shift,
)
from tests.data.trees import write_upcount

DRAWS = 200
NOTHING = {"noise_p": 0.0, "color_p": 0.0, "gamma_p": 0.0}


def photo(height: int = 24, width: int = 32, seed: int = 0) -> np.ndarray:
    """A smooth colourful uint8 image (no saturated pixels, so clipping stays rare)."""
    rng = np.random.default_rng(seed)
    low = rng.integers(40, 215, (3, 4, 3), dtype=np.uint8)
    return cv2.resize(low, (width, height), interpolation=cv2.INTER_LINEAR)


def as_levels(image: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(image).permute(2, 0, 1).float()


def as_image(levels: torch.Tensor) -> np.ndarray:
    return levels.permute(1, 2, 0).to(torch.uint8).numpy()


def device_outputs(config: AugmentConfig, image: np.ndarray, draws: int = DRAWS) -> list:
    """``draws`` augmented copies of ``image``, each sample its own draw."""
    batch = torch.from_numpy(image).permute(2, 0, 1).unsqueeze(0).repeat(draws, 1, 1, 1)
    out = DevicePhotometric(config, seed=7)(batch.contiguous(), 0, list(range(draws)))
    return [o.permute(1, 2, 0).numpy() for o in out]


def cpu_outputs(config: AugmentConfig, image: np.ndarray, draws: int = DRAWS) -> list:
    """``draws`` copies through albumentations' photometric transforms of ``config``."""
    compose = A.Compose(photometric_transforms(config))
    outs = []
    for i in range(draws):
        seed_augmentation(compose, np.random.default_rng(1000 + i))
        outs.append(compose(image=image)["image"])
    return outs


def assert_same_distribution(device: list[float], cpu: list[float]) -> None:
    result = ks_2samp(device, cpu)
    assert result.pvalue > 1e-3, f"KS statistic {result.statistic:.3f}, p {result.pvalue:.2g}"
    spread = np.subtract(*np.percentile(np.concatenate([device, cpu]), [75, 25]))
    assert abs(np.median(device) - np.median(cpu)) <= 0.3 * spread


# ---- same parameters, same pixels -----------------------------------------------------


@pytest.mark.parametrize("gamma", [0.4, 0.93, 2.2])
def test_gamma_equals_albumentations_table(gamma: float) -> None:
    image = photo()
    expected = fpixel.gamma_transform(image, gamma)
    np.testing.assert_array_equal(as_image(gamma_lut(as_levels(image), gamma)), expected)


def test_rgb_shift_equals_albumentations() -> None:
    image = photo()
    shifts = (-23.4, 7.9, 29.2)
    expected = fpixel.shift_rgb(image, *shifts) if hasattr(fpixel, "shift_rgb") else None
    if expected is None:
        expected = np.clip(image.astype(np.float32) + np.array(shifts), 0, 255).astype(np.uint8)
    got = as_image(rgb_shift(as_levels(image), shifts))
    assert np.abs(got.astype(int) - expected.astype(int)).max() <= 1


@pytest.mark.parametrize("order", [(0, 1, 2, 3), (3, 2, 1, 0), (1, 3, 0, 2)])
def test_color_jitter_equals_albumentations(order: tuple[int, ...]) -> None:
    image = photo()
    params = {"brightness": 1.37, "contrast": 0.84, "saturation": 1.15, "hue": 0.06}
    expected = A.ColorJitter(p=1).apply(image, order=list(order), **params)
    got = as_image(color_jitter(as_levels(image), *params.values(), order))
    diff = np.abs(got.astype(int) - expected.astype(int))
    # hue: OpenCV rounds hue to 2-degree steps and S, V to uint8 levels: up to ~5 levels a step
    assert diff.mean() < 1.0 and diff.max() <= 8


# ---- same distributions over many draws -----------------------------------------------


def mean_brightness(images: list) -> list[float]:
    return [float(im.mean()) for im in images]


def test_gamma_distribution() -> None:
    config = AugmentConfig(**{**NOTHING, "gamma_p": 0.8})
    image = photo()
    device, cpu = device_outputs(config, image), cpu_outputs(config, image)
    assert_same_distribution(mean_brightness(device), mean_brightness(cpu))
    unchanged = [np.array_equal(d, image) for d in device]
    assert 0.12 < np.mean(unchanged) < 0.28  # p 0.8: 20 % untouched


def jitter_only(**ranges: float) -> AugmentConfig:
    values = {"brightness": 0.0, "contrast": 0.0, "saturation": 0.0, "hue": 0.0, **ranges}
    return AugmentConfig(**{**NOTHING, "color_p": 1.0, "rgb_shift_weight": 0.0, **values})


def test_brightness_distribution() -> None:
    config, image = jitter_only(brightness=0.8), photo()
    device, cpu = device_outputs(config, image), cpu_outputs(config, image)
    assert_same_distribution(mean_brightness(device), mean_brightness(cpu))


def grey_std(images: list) -> list[float]:
    return [float(cv2.cvtColor(im, cv2.COLOR_RGB2GRAY).std()) for im in images]


def test_contrast_distribution() -> None:
    config, image = jitter_only(contrast=0.2), photo()
    device, cpu = device_outputs(config, image), cpu_outputs(config, image)
    assert_same_distribution(grey_std(device), grey_std(cpu))


def test_saturation_and_hue_distribution() -> None:
    config, image = jitter_only(saturation=0.2, hue=0.1), photo()
    device, cpu = device_outputs(config, image), cpu_outputs(config, image)
    red_minus_blue = [
        [float(im[..., 0].astype(int).mean() - im[..., 2].astype(int).mean()) for im in outs]
        for outs in (device, cpu)
    ]
    assert_same_distribution(*red_minus_blue)


def channel_offsets(images: list, image: np.ndarray) -> np.ndarray:
    return np.array([(im.astype(float) - image).mean(axis=(0, 1)) for im in images])


def test_rgb_shift_distribution() -> None:
    config = AugmentConfig(**{**NOTHING, "color_p": 1.0, "color_jitter_weight": 0.0})
    image = photo()
    device = channel_offsets(device_outputs(config, image), image)
    cpu = channel_offsets(cpu_outputs(config, image), image)
    for channel in range(3):  # each offset uniform in +-30, the channels independent
        assert_same_distribution(list(device[:, channel]), list(cpu[:, channel]))
    assert abs(np.corrcoef(device[:, 0], device[:, 1])[0, 1]) < 0.2


def noise_std(images: list, image: np.ndarray) -> list[float]:
    return [float((im.astype(float) - image).std()) for im in images]


def test_gaussian_noise_distribution() -> None:
    config = AugmentConfig(**{**NOTHING, "noise_p": 1.0, "iso_noise_weight": 0.0})
    image = photo(48, 64)
    device = noise_std(device_outputs(config, image), image)
    cpu = noise_std(cpu_outputs(config, image), image)
    assert_same_distribution(device, cpu)
    # std 0.0124..0.0277 of 255: 3.2..7.1 grey levels
    assert 3.0 < min(device) and max(device) < 7.5


def test_iso_noise_distribution() -> None:
    config = AugmentConfig(**{**NOTHING, "noise_p": 1.0, "gauss_noise_weight": 0.0})
    image = photo(48, 64)
    device = noise_std(device_outputs(config, image), image)
    cpu = noise_std(cpu_outputs(config, image), image)
    assert_same_distribution(device, cpu)
    assert max(device) > 1.0  # the noise is there


def test_whole_recipe_distribution() -> None:
    """The OneOf / p structure: noise, colour and gamma together, as the recipe draws them."""
    config, image = AugmentConfig(), photo()
    device, cpu = device_outputs(config, image), cpu_outputs(config, image)
    assert_same_distribution(mean_brightness(device), mean_brightness(cpu))
    assert_same_distribution(noise_std(device, image), noise_std(cpu, image))


def test_draw_frequencies_follow_the_one_of_structure() -> None:
    config = AugmentConfig()
    draws = [draw_sample(config, np.random.default_rng(i)) for i in range(4000)]
    share = {
        "iso": np.mean([d.iso is not None for d in draws]),  # 0.5 * 0.5
        "gauss": np.mean([d.gauss_std is not None for d in draws]),  # 0.5 * 0.5
        "jitter": np.mean([d.jitter is not None for d in draws]),  # 0.5 * 0.7
        "shift": np.mean([d.rgb_shift is not None for d in draws]),  # 0.5 * 0.3
        "gamma": np.mean([d.gamma is not None for d in draws]),  # 0.8
    }
    expected = {"iso": 0.25, "gauss": 0.25, "jitter": 0.35, "shift": 0.15, "gamma": 0.8}
    for name, value in expected.items():
        assert abs(share[name] - value) < 0.03, (name, share[name])
    gammas = [d.gamma for d in draws if d.gamma is not None]
    assert 0.4 <= min(gammas) and max(gammas) <= 2.2
    brightness = [d.jitter[0] for d in draws if d.jitter is not None]
    assert 0.2 <= min(brightness) < 0.25 and 1.75 < max(brightness) <= 1.8


# ---- reproducibility and the batch ----------------------------------------------------


def batch_of(n: int = 4) -> torch.Tensor:
    return torch.from_numpy(np.stack([photo(seed=i) for i in range(n)])).permute(0, 3, 1, 2)


def test_same_seed_same_batch_and_each_sample_its_own_draw() -> None:
    config, images = AugmentConfig(), batch_of().contiguous()
    first = DevicePhotometric(config, seed=3)(images, 2, [10, 11, 12, 13])
    again = DevicePhotometric(config, seed=3)(images, 2, [10, 11, 12, 13])
    assert torch.equal(first, again)
    other_epoch = DevicePhotometric(config, seed=3)(images, 3, [10, 11, 12, 13])
    other_seed = DevicePhotometric(config, seed=4)(images, 2, [10, 11, 12, 13])
    assert not torch.equal(first, other_epoch) and not torch.equal(first, other_seed)
    # a sample's result depends on its index, not on its place in the batch
    swapped = DevicePhotometric(config, seed=3)(images.flip(0).contiguous(), 2, [13, 12, 11, 10])
    assert torch.equal(swapped.flip(0), first)
    assert images.dtype == first.dtype == torch.uint8


def test_padding_stays_black() -> None:
    config = AugmentConfig(**{**NOTHING, "color_p": 1.0, "color_jitter_weight": 0.0})
    images = torch.zeros(2, 3, 24, 32, dtype=torch.uint8)
    images[:, :, :20, :30] = 128
    out = DevicePhotometric(config, seed=0)(images, 0, [0, 1], torch.tensor([[30, 20]] * 2))
    assert (out[:, :, 20:] == 0).all() and (out[:, :, :, 30:] == 0).all()
    assert (out[:, :, :20, :30] != 128).any()


def test_refuses_a_float_batch() -> None:
    with pytest.raises(ValueError, match="uint8"):
        DevicePhotometric(AugmentConfig(), 0)(torch.zeros(1, 3, 4, 4), 0, [0])


def test_an_empty_draw_leaves_the_sample_alone() -> None:
    from dotloc.data.device_augment import apply_draw

    levels = as_levels(photo())
    assert torch.equal(apply_draw(levels.clone(), SampleDraw()), levels)
    assert math.isclose(float(levels.mean()), float(as_levels(photo()).mean()))


def test_datamodule_hook_augments_training_batches_only(tmp_path) -> None:
    points = [[[10.0, 10.0], [30.0, 20.0]]] * 3
    root = write_upcount(tmp_path / "upcount", {"train": {"0001": points}}, size=(64, 40))
    dm = DotDataModule(
        "upcount", root, (64, 48), (16, 12), batch_size=2, num_workers=0, frame_size=(64, 40),
        mosaic={"p": 0.0}, augment={"photometric": "device"},
    )
    batch = next(iter(dm.train_dataloader()))
    assert batch["image"].dtype == torch.uint8  # the workers leave photometric work to the device
    raw = batch["image"].clone()
    dm.trainer = SimpleNamespace(training=False)
    evaluated = dm.on_after_batch_transfer(dict(batch, image=raw.clone()), 0)["image"]
    dm.trainer = SimpleNamespace(training=True)
    trained = dm.on_after_batch_transfer(dict(batch, image=raw.clone()), 0)["image"]
    assert evaluated.dtype == trained.dtype == torch.float32
    assert not torch.equal(evaluated, trained)
    assert torch.equal(trained, dm.on_after_batch_transfer(dict(batch, image=raw.clone()), 0)["image"])
