"""Validation and test of a sliding-window model run on tiles, exactly like src/eval.py."""

from __future__ import annotations

import numpy as np
import torch

from dotloc.inference.predict_points import predict_points
from dotloc.training.module import DotModule


def _module(tiles) -> DotModule:
    torch.manual_seed(0)
    return DotModule(
        model={"encoder": "resnet18", "encoder_weights": None, "stem": "none", "factor": 1,
               "decoder_channels": [32, 16, 16, 8, 8]},
        loss={"name": "pdl"},
        optimizer={"lr": 1e-3},
        scheduler={},
        extraction={"threshold": 0.2, "kernel": 3, "offset": 0.0, "refine": None},
        evaluation={"mode": "toolkit", "tiles": tiles},
        normalization={"mean": [0.4, 0.4, 0.4], "std": [0.2, 0.2, 0.2]},
        image_size=[128, 64],
        mask_size=[128, 64],
    ).eval()


def test_tiled_validation_gives_the_sliding_window_points() -> None:
    module = _module([2, 2])
    image = torch.randn(2, 3, 64, 128)  # normalised, as validation batches reach the module
    batch = {"image": image, "scale": torch.tensor([2.0, 2.0]), "orig_size": torch.tensor([[256, 128]] * 2)}
    with torch.no_grad():
        outputs = module.network(image)
        got = module.predictions(batch, outputs)
    expected = predict_points(module.network, image, strategy="sliding_window", tiles=(2, 2), threshold=0.2)
    assert len(got) == 2 and all(len(e) > 0 for e in expected)
    for g, e in zip(got, expected):
        e = e.copy()
        e[:, :2] *= 2.0  # network input pixels -> original frame pixels
        order = np.lexsort((e[:, 1], e[:, 0]))
        g = g.numpy()
        np.testing.assert_allclose(g[np.lexsort((g[:, 1], g[:, 0]))], e[order], rtol=0, atol=1e-5)


def test_without_tiles_validation_reads_the_whole_frame_output() -> None:
    module = _module(None)
    assert module.eval_tiles is None
    image = torch.randn(1, 3, 64, 128)
    batch = {"image": image, "scale": torch.tensor([1.0]), "orig_size": torch.tensor([[128, 64]])}
    with torch.no_grad():
        got = module.predictions(batch, module.network(image))[0].numpy()
    expected = predict_points(module.network, image, strategy="full", threshold=0.2)[0]
    assert len(got) == len(expected) > 0
    np.testing.assert_allclose(np.sort(got[:, 0]), np.sort(expected[:, 0]), atol=1e-5)
