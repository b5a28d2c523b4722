"""The LightningModule: the Dot network trained with PDL or MSE and deep supervision."""

from __future__ import annotations

import math
from typing import Any

import lightning as L
import torch

from dotloc.data.seeding import seed_epoch
from dotloc.errors import ConfigError, NonFiniteLossError
from dotloc.evaluation.metric import LocalizationMetrics
from dotloc.inference.predict_points import predict_points
from dotloc.losses import build_loss, loss_readout
from dotloc.models import build_model
from dotloc.option_types import tile_counts
from dotloc.point_extraction import extract_points
from dotloc.targets import gaussian_targets, point_sigmas
from dotloc.training.optim import build_optimizer, build_scheduler

NONFINITE = ("raise", "skip")


class DotModule(L.LightningModule):
    """Dot localisation, trained the way the authors trained it.

    Args:
        model: :func:`dotloc.build_model` arguments (``encoder``, ``stem``, ``factor``,
            ``encoder_weights``, options such as ``decoder_attention``), and two ways to run
            it that change no result: ``channels_last`` (weights and input batches in NHWC
            memory order, faster convolutions on tensor cores) and ``compile``
            (``torch.compile`` of the network, in place: checkpoints keep their keys).
        loss: ``name`` (``pdl`` or ``mse``) and the loss's options.
        optimizer: ``name``, ``lr``, ``weight_decay``.
        scheduler: ``name`` (``cosine_epoch``, the authors' schedule, ``warmup_cosine`` or
            ``none``) and the schedule's options (``eta_min``, ``warmup_epochs``).
        extraction: point-extraction options for validation and test (``threshold``,
            ``kernel``, ``offset``, ``refine``).
        evaluation: ``mode`` (``toolkit`` or ``strict``) of the L-AP metric.
        normalization: ``mean`` and ``std`` of the training data (stored with the model).
        image_size, mask_size: network input and mask size, (w, h).
        nonfinite: ``raise`` (stop, naming the batch's images) or ``skip`` (skip the batch and count).
        targets: Gaussian target options: ``sigma`` and ``radius`` (0.5, 1: the paper),
            ``subpixel``, ``sigma_mode`` (``fixed``, ``altitude``, ``density``) and the options
            of :func:`dotloc.targets.point_sigmas`.
    """

    def __init__(
        self,
        model: dict[str, Any],
        loss: dict[str, Any],
        optimizer: dict[str, Any],
        scheduler: dict[str, Any],
        extraction: dict[str, Any],
        evaluation: dict[str, Any],
        normalization: dict[str, list[float]],
        image_size: list[int],
        mask_size: list[int],
        nonfinite: str = "raise",
        targets: dict[str, Any] | None = None,
    ) -> None:
        super().__init__()
        if nonfinite not in NONFINITE:
            raise ConfigError(f"nonfinite must be one of {NONFINITE}; got {nonfinite!r}.")
        loss = dict(loss)
        loss_name = loss.pop("name")
        model = dict(model)
        weights = model.pop("encoder_weights", None)
        model.setdefault("readout", loss_readout(loss_name))
        self.network = build_model(encoder_weights=weights, **model)  # checks both flags
        self.channels_last = bool(model.get("channels_last", False))
        self.network.set_normalization(normalization["mean"], normalization["std"])
        targets = dict(targets or {})
        self.target_options = targets
        # sub-pixel targets, unless the loss options say otherwise (as the loss options of earlier checkpoints do)
        subpixel = bool(loss.pop("subpixel", targets.get("subpixel", False)))
        self.loss_fn = build_loss(loss_name, factor=self.network.factor, subpixel=subpixel, **loss)
        # Stored so a checkpoint rebuilds the network without downloading weights again.
        self.save_hyperparameters(
            {
                "model": dict(self.network.config),
                "loss": {"name": loss_name, **loss},
                "optimizer": dict(optimizer),
                "scheduler": dict(scheduler),
                "extraction": dict(extraction),
                "evaluation": dict(evaluation),
                "normalization": {k: [float(v) for v in vals] for k, vals in normalization.items()},
                "readout": self.network.readout,
                "image_size": list(image_size),
                "mask_size": list(mask_size),
                "nonfinite": nonfinite,
                "targets": targets,
            }
        )
        self.image_size = tuple(int(v) for v in image_size)
        self.mask_size = tuple(int(v) for v in mask_size)
        self.extraction = dict(extraction)
        mode = evaluation.get("mode", "toolkit")
        tiles = evaluation.get("tiles")  # validate / test with a sliding window (tile-trained models)
        self.eval_tiles = None if tiles is None else tile_counts(tiles)
        self.val_metrics = LocalizationMetrics(mode=mode)
        self.test_metrics = LocalizationMetrics(mode=mode)
        self.skipped_batches = 0
        self.test_results: dict[str, Any] = {}
        # the name test metrics are logged under: "test", or "test_held_out" for a second test
        # on the synthetic set's held-out styles (see dotloc.training.train_task)
        self.test_stage = "test"

    # -- shared ---------------------------------------------------------------------------
    def forward(self, images: torch.Tensor) -> list[torch.Tensor]:
        return self.network(images)

    def targets(self, batch: dict[str, Any], outputs: list[torch.Tensor]) -> torch.Tensor:
        """Gaussian target masks for the batch at the outputs' mask size."""
        mask_h, mask_w = outputs[0].shape[-2:]
        f = self.network.factor
        opts = dict(self.target_options)
        sigma, radius = float(opts.pop("sigma", 0.5)), int(opts.pop("radius", 1))
        subpixel = bool(opts.pop("subpixel", False))
        mode = opts.pop("sigma_mode", "fixed")
        sigmas: Any = sigma
        if mode != "fixed":
            altitudes = batch.get("point_altitude") or batch.get("altitude")
            sigmas = point_sigmas(batch["points"], mode, sigma, f, altitudes, **opts)
            largest = max((float(s.max()) for s in sigmas if s.numel()), default=sigma)
            radius = max(radius, math.ceil(2 * largest))
        return gaussian_targets(
            batch["points"], image_size=(mask_w * f, mask_h * f), mask_size=(mask_w, mask_h),
            sigma=sigmas, radius=radius, device=outputs[0].device, subpixel=subpixel,
        )

    def compute_loss(self, batch: dict[str, Any]) -> tuple[dict[str, torch.Tensor], list[torch.Tensor]]:
        images = batch["image"]
        if self.channels_last:
            images = images.contiguous(memory_format=torch.channels_last)
        outputs = self.network(images)
        target = self.targets(batch, outputs)
        losses = self.loss_fn(outputs, target, batch["points"], epoch=self.current_epoch)
        return losses, outputs

    def predictions(self, batch: dict[str, Any], outputs: list[torch.Tensor]) -> list[torch.Tensor]:
        """Points (x, y, conf) per image in original frame pixels; points in the padding dropped."""
        main = outputs[0]
        if self.eval_tiles is None:
            points = extract_points(
                main, factor=self.network.factor, readout=self.network.readout,
                offsets=getattr(outputs, "offsets", None), **self.extraction,
            )
        else:  # each tile through the network on its own, as src/eval.py strategy=sliding_window
            tiled = predict_points(
                self.network, batch["image"], strategy="sliding_window", tiles=self.eval_tiles,
                batch_size=int(batch["image"].shape[0]), half=False, **self.extraction,
            )
            points = [torch.from_numpy(p).to(main.device) for p in tiled]
        scale = batch["scale"].to(main.device, torch.float32)
        sizes = batch["orig_size"].to(main.device)
        out = []
        for b, p in enumerate(points):
            p = p.clone()
            p[:, :2] *= scale[b]
            inside = (p[:, 0] < sizes[b, 0]) & (p[:, 1] < sizes[b, 1])
            out.append(p[inside])
        return out

    # -- training -------------------------------------------------------------------------
    def training_step(self, batch: dict[str, Any], batch_idx: int):
        if batch["image"].shape[0] == 0:  # every sample of the batch was unreadable (on_error=skip)
            return None
        losses, _ = self.compute_loss(batch)
        loss = losses["loss"]
        finite = torch.isfinite(loss.detach()).float()
        if self.trainer.world_size > 1:
            finite = self.trainer.strategy.reduce(finite, reduce_op="min")
        if finite.item() < 1:
            names = ", ".join(batch.get("stem", [])[:16])
            if self.hparams.nonfinite == "raise":
                raise NonFiniteLossError(
                    f"Non-finite loss ({loss.item()}) at epoch {self.current_epoch}, step "
                    f"{self.global_step}, on a batch of images: {names}. Check these images and "
                    f"labels, lower optimizer.lr, or run with nonfinite=skip to skip such batches."
                )
            self.skipped_batches += 1
            self.log("train/skipped_batches", float(self.skipped_batches), on_step=True)
            return None
        batch_size = batch["image"].shape[0]
        for name, value in losses.items():
            self.log(f"train/{name}", value, on_step=True, on_epoch=True, prog_bar=name == "loss", batch_size=batch_size)
        return loss

    def on_train_epoch_start(self) -> None:
        # Dropout and drop path draw from the global generators: seeded from (seed, epoch), a
        # run resumed at an epoch boundary draws what the uninterrupted run drew.
        seed_epoch(self.current_epoch)

    def on_train_epoch_end(self) -> None:
        if self.skipped_batches:
            self.print(f"Skipped {self.skipped_batches} batches with a non-finite loss so far.")

    # -- validation / test ----------------------------------------------------------------
    def _eval_step(self, batch: dict[str, Any], metrics: LocalizationMetrics, stage: str) -> None:
        if batch["image"].shape[0] == 0:  # every sample of the batch was unreadable (on_error=skip)
            return
        losses, outputs = self.compute_loss(batch)
        self.log(f"{stage}/loss", losses["loss"], on_epoch=True, sync_dist=True, batch_size=batch["image"].shape[0])
        preds = self.predictions(batch, outputs)
        metrics.update(preds, batch["orig_points"], batch["sequence"], batch["frame"], batch["index"],
                       batch.get("orig_size"))

    def validation_step(self, batch: dict[str, Any], batch_idx: int) -> None:
        self._eval_step(batch, self.val_metrics, "val")

    def test_step(self, batch: dict[str, Any], batch_idx: int) -> None:
        self._eval_step(batch, self.test_metrics, self.test_stage)

    def _log_metrics(self, metrics: LocalizationMetrics, stage: str, keep_frames: bool = False) -> dict[str, Any]:
        values = metrics.compute()
        if keep_frames:  # every rank's frames (compute gathered them), for the run's frames file
            self.test_frames = metrics.report().frames
        scalars = {f"{stage}/{k}": float(v) for k, v in values.items() if isinstance(v, (int, float))}
        self.log_dict(scalars, sync_dist=False)
        metrics.reset()
        return values

    def on_validation_epoch_end(self) -> None:
        self._log_metrics(self.val_metrics, "val")

    def on_test_epoch_end(self) -> None:
        self.test_results = self._log_metrics(self.test_metrics, self.test_stage, keep_frames=True)

    # -- optimisation ---------------------------------------------------------------------
    def configure_optimizers(self):
        opt_cfg = dict(self.hparams.optimizer)
        optimizer = build_optimizer(self.parameters(), **opt_cfg)
        sched_cfg = dict(self.hparams.scheduler)
        name = sched_cfg.pop("name", "cosine_epoch")
        if name in (None, "none"):  # a constant rate: the trainer's step counts are not needed
            return optimizer
        per_epoch = self.steps_per_epoch()
        total = self.trainer.estimated_stepping_batches
        total = int(total) if math.isfinite(total) else per_epoch * max(1, self.trainer.max_epochs or 1)
        scheduler = build_scheduler(optimizer, per_epoch, total, name, **sched_cfg)
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": scheduler, "interval": "step"}}

    def steps_per_epoch(self) -> int:
        """Optimiser steps in one training epoch."""
        trainer = self.trainer
        if trainer.max_epochs and trainer.max_epochs > 0:
            total = trainer.estimated_stepping_batches
            if math.isfinite(total):
                return max(1, int(total // trainer.max_epochs))
        batches = trainer.num_training_batches
        if not math.isfinite(batches):
            return 1
        return max(1, math.ceil(batches / trainer.accumulate_grad_batches))
