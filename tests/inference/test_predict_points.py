"""``predict_points``: inputs, outputs in original pixels, options passed through, errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import dotloc.inference
from dotloc.errors import ConfigError, DataError
from dotloc.inference import predict_points
from dotloc.point_extraction import extract_points
from tests.conftest import dot_image, expected_points, sorted_xy


def test_points_are_float32_arrays_in_frame_pixels_sorted_by_confidence(peak_model) -> None:
    image = dot_image(200, 120, [(10, 10), (101, 57), (190, 110)])
    image[57, 101] = 120  # a dimmer dot: lower confidence
    points = predict_points(peak_model, [image, np.zeros_like(image)])
    assert len(points) == 2
    assert points[0].dtype == np.float32 and points[0].shape == (3, 3)
    assert points[1].shape == (0, 3)
    np.testing.assert_array_equal(points[0][-1, :2], [100.0, 56.0])
    assert (np.diff(points[0][:, 2]) <= 0).all()
    np.testing.assert_array_equal(
        sorted_xy(points[0]), expected_points([(10, 10), (101, 57), (190, 110)], 4)
    )


def test_full_frame_equals_extract_points_on_the_network_output(tiny_model) -> None:
    x = torch.randn(2, 3, 120, 200)  # not a multiple of 128: the network pads internally
    got = predict_points(tiny_model, x, threshold=0.3)
    with torch.no_grad():
        logits = tiny_model(x)[0]
    assert logits.shape == (2, 1, 30, 50)
    want = extract_points(logits, 4, threshold=0.3)
    for g, w in zip(got, want):
        assert len(g) == len(w) > 0
        np.testing.assert_allclose(sorted_xy(g), sorted_xy(w.numpy()), atol=0)


def test_uint8_frames_are_normalised_with_the_models_mean_and_std(tiny_model) -> None:
    rng = np.random.default_rng(0)
    frames = [rng.integers(0, 256, (96, 160, 3), dtype=np.uint8) for _ in range(2)]
    from_uint8 = predict_points(tiny_model, frames)
    batch = torch.from_numpy(np.stack(frames)).permute(0, 3, 1, 2)
    from_tensor = predict_points(tiny_model, tiny_model.normalize(batch))
    from_uint8_tensor = predict_points(tiny_model, batch)
    for a, b, c in zip(from_uint8, from_tensor, from_uint8_tensor):
        assert len(a) > 0
        np.testing.assert_allclose(sorted_xy(a), sorted_xy(b))
        np.testing.assert_allclose(sorted_xy(a), sorted_xy(c))


def test_batch_size_does_not_change_the_points_even_with_mixed_sizes(tiny_model) -> None:
    rng = np.random.default_rng(1)
    frames = [
        rng.integers(0, 256, shape, dtype=np.uint8)
        for shape in [(64, 96, 3), (64, 96, 3), (80, 72, 3), (64, 96, 3)]
    ]
    one = predict_points(tiny_model, frames, batch_size=1)
    three = predict_points(tiny_model, frames, batch_size=3)
    assert len(one) == len(three) == 4
    for a, b in zip(one, three):
        np.testing.assert_allclose(sorted_xy(a), sorted_xy(b))
        np.testing.assert_allclose(np.sort(a[:, 2]), np.sort(b[:, 2]), atol=1e-5)


def test_one_tile_sliding_window_is_the_full_frame(tiny_model) -> None:
    x = torch.randn(1, 3, 128, 192)
    (full,) = predict_points(tiny_model, x)
    (sw,) = predict_points(tiny_model, x, strategy="sliding_window", tiles=1)
    np.testing.assert_array_equal(full, sw)


def blobs(image: np.ndarray) -> np.ndarray:
    """Each white pixel grown to a 4 x 4 block, so that halving keeps a white pixel of it."""
    out = image.copy()
    for dy in range(4):
        for dx in range(4):
            out = np.maximum(out, np.roll(image, (dy, dx), axis=(0, 1)))
    return out


def test_input_size_resizes_and_maps_points_back(peak_model) -> None:
    dots = [(100, 60), (401, 201), (16, 240)]
    image = blobs(dot_image(512, 256, dots))
    (points,) = predict_points(peak_model, [image], input_size=(256, 128))
    assert peak_model.calls == [(1, 3, 128, 256)]
    assert len(points) == 3
    # the peak model quantises to its 4-px cells at half resolution: 8 frame pixels
    np.testing.assert_allclose(sorted_xy(points), np.array(sorted(dots), np.float32), atol=8)


def test_sliding_window_with_input_size_resizes_each_tile(peak_model) -> None:
    image = dot_image(256, 128, [(40, 20), (200, 100)])
    (points,) = predict_points(
        peak_model, [image], strategy="sliding_window", tiles=(2, 1), input_size=(256, 256)
    )
    assert peak_model.calls == [(1, 3, 256, 256)] * 2
    np.testing.assert_allclose(sorted_xy(points), [[40, 20], [200, 100]], atol=2)


def test_extraction_options_pass_through(peak_model) -> None:
    image = dot_image(64, 64, [(9, 30)])
    (plain,) = predict_points(peak_model, [image])
    (centred,) = predict_points(peak_model, [image], offset="center")
    np.testing.assert_allclose(centred[:, :2] - plain[:, :2], [[1.5, 1.5]])
    # as an MSE-trained model the peak reads 10 / 500 = 0.02: below 0.2, above 0.01
    assert len(predict_points(peak_model, [image], readout="mse")[0]) == 0
    assert len(predict_points(peak_model, [image], readout="mse", threshold=0.01)[0]) == 1
    peak_model.readout = "mse"
    assert len(predict_points(peak_model, [image])[0]) == 0
    assert len(predict_points(peak_model, [image], threshold=0.9999)[0]) == 0


def test_public_api_is_exported() -> None:
    assert dotloc.inference.predict_points is predict_points
    assert dotloc.inference.STRATEGIES == ("full", "sliding_window", "auto")


@pytest.mark.parametrize(
    ("images", "kwargs", "error", "message"),
    [
        (
            [np.zeros((32, 32, 3), np.uint8)],
            {"strategy": "tiles"},
            ConfigError,
            "full, sliding_window",
        ),
        ([np.zeros((32, 32, 3), np.float32)], {}, DataError, "uint8"),
        ([np.zeros((32, 32), np.uint8)], {}, DataError, "H x W x 3"),
        ([np.zeros((32, 32, 4), np.uint8)], {}, DataError, "RGBA"),
        (torch.zeros(3, 32, 32), {}, DataError, r"\(B, 3, H, W\)"),
        ([np.zeros((32, 32, 3), np.uint8)], {"half": True}, ConfigError, "CUDA"),
        ([np.zeros((32, 32, 3), np.uint8)], {"batch_size": 0}, ConfigError, "batch_size"),
        ([np.zeros((32, 32, 3), np.uint8)], {"input_size": (32,)}, ConfigError, "width, height"),
        (
            [np.zeros((32, 32, 3), np.uint8)],
            {"strategy": "sliding_window", "tiles": 16},
            ConfigError,
            "fewer tiles",
        ),
    ],
)
def test_bad_input_is_refused_with_a_message(peak_model, images, kwargs, error, message) -> None:
    with pytest.raises(error, match=message):
        predict_points(peak_model, images, **kwargs)


def test_a_model_in_training_mode_is_refused(peak_model) -> None:
    peak_model.train()
    with pytest.raises(ConfigError, match="eval"):
        predict_points(peak_model, [np.zeros((32, 32, 3), np.uint8)])
