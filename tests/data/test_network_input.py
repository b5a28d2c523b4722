"""Pad / resize to the network input, and normalisation."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from dotloc.data.network_input import Normalizer, fit_to_network, normalize_batch, to_chw_uint8
from dotloc.errors import ConfigError, DataError


def test_pad_keeps_points_in_place() -> None:
    image = np.full((54, 96, 3), 200, np.uint8)
    points = np.array([[0, 0], [95, 53], [10.5, 20.25]], np.float32)
    out, moved, scale = fit_to_network(image, points, (96, 64), "pad")
    assert out.shape == (64, 96, 3) and (out[54:] == 0).all() and (out[:54] == 200).all()
    np.testing.assert_array_equal(moved, points)
    assert scale == (1.0, 1.0)


def test_resize_like_the_authors() -> None:
    image = np.zeros((2160 // 20, 3840 // 20, 3), np.uint8)  # 192 x 108
    points = np.array([[100, 54]], np.float32)
    out, moved, scale = fit_to_network(image, points, (192, 112), "resize")
    assert out.shape == (112, 192, 3)
    np.testing.assert_allclose(moved, [[100, 54 * 112 / 108]], rtol=1e-6)
    assert scale == (1.0, pytest.approx(108 / 112))
    np.testing.assert_allclose(moved * np.array(scale, np.float32), points, rtol=1e-6)


def test_pad_refuses_a_larger_frame_and_unknown_mode() -> None:
    with pytest.raises(
        DataError, match=r"frame.jpg: 100x60 is larger than the network input 96x64"
    ):
        fit_to_network(
            np.zeros((60, 100, 3), np.uint8), np.zeros((0, 2)), (96, 64), "pad", "frame.jpg"
        )
    with pytest.raises(ConfigError, match="data.pad_mode"):
        fit_to_network(np.zeros((60, 90, 3), np.uint8), np.zeros((0, 2)), (96, 64), "crop")


def test_normalizer_matches_the_formula_and_the_device_path() -> None:
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (20, 30, 3), dtype=np.uint8)
    mean, std = (0.44, 0.45, 0.41), (0.22, 0.20, 0.21)
    expected = (image.transpose(2, 0, 1) / 255.0 - np.array(mean)[:, None, None]) / np.array(std)[
        :, None, None
    ]
    out = Normalizer(mean, std)(image)
    assert out.dtype == torch.float32 and out.shape == (3, 20, 30)
    np.testing.assert_allclose(out.numpy(), expected, atol=1e-5)
    device = normalize_batch(to_chw_uint8(image)[None], mean, std)
    np.testing.assert_allclose(device[0].numpy(), expected, atol=1e-5)
    with pytest.raises(ConfigError, match="data.mean / data.std"):
        Normalizer((0.5, 0.5), (0.2, 0.2, 0.2))


class _Images(torch.utils.data.Dataset):
    def __init__(self, images: list[np.ndarray]) -> None:
        self.images = images

    def __len__(self) -> int:
        return len(self.images)

    def __getitem__(self, index: int) -> torch.Tensor:
        return to_chw_uint8(self.images[index])


def test_uint8_batches_are_stacked_channels_last_without_a_transpose() -> None:
    from dotloc.data.collate import stack_images

    rng = np.random.default_rng(1)
    images = [rng.integers(0, 256, (6, 10, 3), dtype=np.uint8) for _ in range(4)]
    view = to_chw_uint8(images[0])
    assert view.shape == (3, 6, 10) and view.data_ptr() == images[0].ctypes.data  # no copy
    expected = torch.from_numpy(np.stack([im.transpose(2, 0, 1) for im in images]))
    batch = stack_images([to_chw_uint8(im) for im in images])
    assert batch.shape == (4, 3, 6, 10) and torch.equal(batch, expected)
    assert batch.is_contiguous(memory_format=torch.channels_last)
    loader = torch.utils.data.DataLoader(_Images(images), batch_size=4, num_workers=1, collate_fn=stack_images)
    from_worker = next(iter(loader))
    assert torch.equal(from_worker, expected)
    mean, std = (0.44, 0.45, 0.41), (0.22, 0.20, 0.21)
    normalised = normalize_batch(from_worker, mean, std)
    assert normalised.is_contiguous()
    assert torch.equal(normalised, normalize_batch(expected, mean, std))
    contiguous = [torch.from_numpy(im.transpose(2, 0, 1).copy()) for im in images]
    assert stack_images(contiguous).is_contiguous()  # anything else: default_collate
