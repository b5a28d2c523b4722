"""Images for the logs: sample prediction overlays each validation epoch, the L-AP plot after test.

Both are written into the run directory and logged to every logger that takes images (W&B,
MLflow, TensorBoard: :mod:`dotloc.training.loggers`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import torch
from lightning.pytorch.callbacks import Callback

from dotloc.reporting.plots import draw_points, plot_lap_curves
from dotloc.training.loggers import log_image_file, log_images


def denormalize(image: torch.Tensor, mean: torch.Tensor, std: torch.Tensor) -> np.ndarray:
    """(3, H, W) normalised tensor back to an HxWx3 uint8 RGB array."""
    x = image.detach().float().cpu() * std.cpu().view(-1, 1, 1) + mean.cpu().view(-1, 1, 1)
    return (x.clamp(0, 1) * 255).round().byte().permute(1, 2, 0).numpy()


class PredictionSamples(Callback):
    """Draws the first validation batch's predictions (red) and ground truth (green).

    PNGs go to ``<run dir>/samples/``; they are logged as ``val/samples`` too.
    """

    def __init__(self, run_dir: str | os.PathLike, n_images: int = 4, every_n_epochs: int = 1) -> None:
        self.dir = Path(run_dir) / "samples"
        self.n_images = n_images
        self.every = max(1, every_n_epochs)

    def on_validation_batch_end(self, trainer, pl_module, outputs, batch, batch_idx, dataloader_idx=0) -> None:
        if batch_idx != 0 or trainer.sanity_checking or not trainer.is_global_zero:
            return
        if trainer.current_epoch % self.every or self.n_images <= 0:
            return
        with torch.no_grad():
            outputs = pl_module.network(batch["image"][: self.n_images])
        net = pl_module.network
        preds = pl_module.predictions({k: v[: self.n_images] for k, v in batch.items() if k in ("image", "scale", "orig_size")}, outputs)
        images = []
        for b, pred in enumerate(preds):
            image = denormalize(batch["image"][b], net.mean, net.std)
            scale = batch["scale"][b].cpu().numpy()
            gt = batch["orig_points"][b].cpu().numpy() / scale
            images.append(draw_points(image, pred[:, :2].cpu().numpy() / scale, gt))
        self.dir.mkdir(parents=True, exist_ok=True)
        import cv2  # speed: OpenCV loads only when a sample image is written

        grid = np.concatenate(images, axis=1) if len({i.shape for i in images}) == 1 else images[0]
        cv2.imwrite(str(self.dir / f"val_epoch{trainer.current_epoch:03d}.png"), cv2.cvtColor(grid, cv2.COLOR_RGB2BGR))
        log_images(trainer, "val/samples", images, step=trainer.global_step)


class LapPlot(Callback):
    """After test: the L-AP-vs-threshold PNG in the run directory (and in the loggers), one curve per
    test of the run. With a second test on held-out styles (``test_held_out``) the curves are
    labelled ``test, in-style`` and ``test_held_out, held-out styles``."""

    def __init__(self, run_dir: str | os.PathLike, label: str = "test") -> None:
        self.path = Path(run_dir) / "lap_curve.png"
        self.label = label
        self.curves: dict[str, dict] = {}

    def on_test_end(self, trainer, pl_module) -> None:
        values = getattr(pl_module, "test_results", None)
        if not values or not trainer.is_global_zero or not values.get("ap"):
            return
        self.curves[getattr(pl_module, "test_stage", "test")] = values["ap"]
        plot_lap_curves(lap_curve_labels(self.curves, self.label), self.path)
        log_image_file(trainer, "test/lap_curve", self.path)


def lap_curve_labels(curves: dict[str, dict], label: str = "test") -> dict[str, dict]:
    """The curves of a run's tests (by stage: ``test``, ``test_held_out``) under their plot
    labels: ``label`` for the one test, ``<label>, in-style`` beside a held-out test."""
    held_out = "test_held_out" in curves
    names = {
        "test": f"{label}, in-style" if held_out else label,
        "test_held_out": "test_held_out, held-out styles",
    }
    return {names.get(stage, stage): curve for stage, curve in curves.items()}
