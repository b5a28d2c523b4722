"""A frame too large for ``strategy=full`` is refused before it runs, with the sliding-window
command to use; ``strategy=auto`` tiles it by itself (dotloc.inference.memory)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.inference import memory, predict_points
from tests.conftest import PeakModel, sorted_xy, spread_dot_model

BIG = (4400, 4000)  # 17.6 megapixels: above the size that is never checked


def test_the_estimate_scales_with_the_frame_and_gives_a_grid_that_fits() -> None:
    model = spread_dot_model()
    per_pixel = memory.bytes_per_pixel(model)
    assert per_pixel > 0
    cpu = torch.device("cpu")
    need = per_pixel * 12000 * 8000
    assert memory.check_full_frame(model, 12000, 8000, cpu, free=int(2 * need)) is None
    grid = memory.check_full_frame(model, 12000, 8000, cpu, free=int(need / 10))
    assert grid == (4, 4)  # ceil(sqrt(10 / 0.8)) = 4: each tile needs 1/16 <= 0.08
    assert memory.check_full_frame(model, 640, 384, cpu, free=1) is None  # small: unchecked


def test_the_refusal_names_the_command_to_run() -> None:
    argv = ["src/predict.py", "ckpt=m.ckpt", "input=big.jpg", "strategy=full", "tiles=[2,2]"]
    assert memory.command_with((3, 3), argv) == (
        "python src/predict.py ckpt=m.ckpt input=big.jpg strategy=sliding_window tiles=[3,3]"
    )
    assert memory.command_with((3, 3), ["pytest"]) == "strategy='sliding_window', tiles=(3, 3)"


@pytest.fixture
def little_memory(monkeypatch):
    monkeypatch.setattr(memory, "free_bytes", lambda device: 10_000_000)


def test_full_is_refused_and_auto_tiles_by_itself(little_memory) -> None:
    image = np.zeros((BIG[1], BIG[0], 3), np.uint8)
    for x, y in [(10, 20), (2300, 1990), (4390, 3990)]:
        image[y, x] = 255
    model = PeakModel(factor=4).eval()
    with pytest.raises(ConfigError) as info:
        predict_points(model, [image], strategy="full")
    message = str(info.value)
    assert f"strategy=full on a {BIG[0]}x{BIG[1]} frame needs about" in message
    assert "strategy='sliding_window', tiles=(2, 2)" in message and "strategy=auto" in message
    auto = predict_points(model, [image], strategy="auto")
    tiled = predict_points(model, [image], strategy="sliding_window", tiles=(2, 2))
    np.testing.assert_array_equal(sorted_xy(auto[0]), sorted_xy(tiled[0]))
    assert sorted_xy(auto[0]).tolist() == [[8, 20], [2300, 1988], [4388, 3988]]
