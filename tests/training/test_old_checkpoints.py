"""Checkpoints written before losses, optimisers and schedulers were built through their
registries (and before the model/ config group) still load in eval / predict, and their stored
hyper-parameters still build the training module."""

from __future__ import annotations

import numpy as np
import torch

from dotloc.checkpoint import load_model
from dotloc.inference.predict_points import predict_points
from dotloc.losses import PDLLoss
from dotloc.training.module import DotModule

#: ``hyper_parameters`` as DotModule.save_hyperparameters wrote them before (dotloc 0.1 as of
#: commit f556df0): PDL's options carry ``subpixel``, the optimiser and schedule are named dicts.
OLD_HPARAMS = {
    "model": {
        "encoder": "resnet18", "stem": "pd", "factor": 4, "in_channels": 3, "classes": 1,
        "decoder_channels": [32, 16, 16, 8, 8], "n_heads": 3, "decoder_attention": None,
        "readout": "sigmoid", "stem_options": {}, "offset_head": False, "pad_mode": "replicate",
    },
    "loss": {
        "name": "pdl", "w_neg": 0.25, "w_obj": 1.0, "w_reg": 2.0, "head_weights": [1.0, 0.5, 0.25],
        "aux_neg_weight": 1.0, "alpha": 2.0, "beta": 4.0, "score_offset": 2.5, "match_score": 0.5,
        "warmup": [0.1, 25.0, 0.2], "kernel": 3, "offset_weight": 0.0, "subpixel": True,
    },
    "optimizer": {"name": "adamw", "lr": 1.0e-3, "weight_decay": 0.01},
    "scheduler": {"name": "warmup_cosine", "eta_min": 0.0, "warmup_epochs": 1},
    "extraction": {"threshold": 0.2, "kernel": 3, "offset": "center", "refine": None},
    "evaluation": {"mode": "toolkit", "tiles": None},
    "normalization": {"mean": [0.4, 0.42, 0.38], "std": [0.21, 0.2, 0.22]},
    "readout": "sigmoid",
    "image_size": [128, 64],
    "mask_size": [32, 16],
    "nonfinite": "raise",
    "targets": {"sigma": 0.5, "radius": 1, "subpixel": False, "sigma_mode": "fixed"},
}


def _module(hparams: dict) -> DotModule:
    args = {k: v for k, v in hparams.items() if k != "readout"}
    return DotModule(**args)


def test_old_hyper_parameters_build_the_same_module() -> None:
    torch.manual_seed(0)
    module = _module(OLD_HPARAMS)
    # the loss options' own subpixel wins over targets.subpixel, as before
    assert isinstance(module.loss_fn, PDLLoss) and module.loss_fn.subpixel is True
    assert module.network.config == OLD_HPARAMS["model"]
    assert module.hparams.optimizer["name"] == "adamw"


def test_an_old_lightning_checkpoint_loads_and_predicts(tmp_path) -> None:
    torch.manual_seed(0)
    module = _module(OLD_HPARAMS)
    path = tmp_path / "best-epoch001.ckpt"
    torch.save(
        {
            "epoch": 1, "global_step": 10, "pytorch-lightning_version": "2.6.0",
            "state_dict": module.state_dict(), "hyper_parameters": OLD_HPARAMS,
        },
        path,
    )
    model, hparams = load_model(path)
    assert model.config == OLD_HPARAMS["model"] and hparams["loss"]["name"] == "pdl"
    assert torch.equal(model.mean, torch.tensor(OLD_HPARAMS["normalization"]["mean"]))
    image = np.random.default_rng(0).integers(0, 256, (64, 128, 3), dtype=np.uint8)
    got = predict_points(model, [image], threshold=0.0)
    module.network.eval()
    expected = predict_points(module.network, [image], threshold=0.0)
    assert got[0].shape == expected[0].shape and got[0].shape[1] == 3 and len(got[0]) > 0
    np.testing.assert_array_equal(got[0], expected[0])
