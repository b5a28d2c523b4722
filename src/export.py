"""Export a dotloc checkpoint to ONNX (dynamic batch), checked against PyTorch.

    python src/export.py ckpt=model.ckpt                      # writes model.onnx beside it
    python src/export.py ckpt=model.ckpt out=m.onnx height=2160 width=3840 all_heads=true

The graph's input is the normalised (B, 3, height, width) batch; its output the main head's
logits. The normalisation, factor and readout are stored in the file's metadata, so
``dotloc.inference.OnnxDotModel(path)`` runs it without the checkpoint. height and width default
to the training size stored in the checkpoint, else 384 x 640.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import hydra
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

log = logging.getLogger("dotloc.export")


@dataclass
class ExportConfig:
    """Options of ``src/export.py``."""

    ckpt: str = MISSING  # dotloc checkpoint (from training or src/convert.py)
    out: str | None = None  # default: the checkpoint's path with .onnx
    opset: int = 17
    height: int | None = None  # example input height; default: training size, else 384
    width: int | None = None  # example input width; default: training size, else 640
    all_heads: bool = False  # export every deep-supervision head, not only the main one
    dynamic_hw: bool = False  # also dynamic height/width (refused unless it checks out)
    check: bool = True  # compare onnxruntime with PyTorch on a batch of two
    # Run in the current directory, without Hydra's outputs/ folder or log files.
    defaults: list[Any] = field(
        default_factory=lambda: ["_self_", {"override hydra/job_logging": "stdout"}]
    )
    hydra: Any = field(
        default_factory=lambda: {
            "run": {"dir": "."},
            "output_subdir": None,
            "job": {"chdir": False},
        }
    )


ConfigStore.instance().store(name="export", node=ExportConfig)


def run(cfg: DictConfig) -> Path:
    """Export the checkpoint ``cfg.ckpt``; returns the path written."""
    from dotloc.checkpoint import load_model
    from dotloc.errors import ConfigError
    from dotloc.inference.onnx_export import DEFAULT_SIZE, export_onnx, training_size

    if OmegaConf.is_missing(cfg, "ckpt"):
        raise ConfigError("ckpt is required: python src/export.py ckpt=path/to/model.ckpt")
    ckpt = Path(cfg.ckpt).expanduser()
    model, hparams = load_model(ckpt)
    height, width = training_size(hparams) or DEFAULT_SIZE
    height = int(cfg.height) if cfg.height is not None else height
    width = int(cfg.width) if cfg.width is not None else width
    out = Path(cfg.out).expanduser() if cfg.out else ckpt.with_suffix(".onnx")
    report = export_onnx(
        model,
        out,
        height=height,
        width=width,
        opset=int(cfg.opset),
        all_heads=bool(cfg.all_heads),
        dynamic_hw=bool(cfg.dynamic_hw),
        check=bool(cfg.check),
    )
    checked = (
        "" if report.max_abs_diff is None else f", max |onnx - torch| = {report.max_abs_diff:.2e}"
    )
    log.info(
        "wrote %s: input (batch, 3, %d, %d), outputs %s%s",
        report.path,
        report.height,
        report.width,
        ", ".join(report.outputs),
        checked,
    )
    return report.path


@hydra.main(config_path=None, config_name="export", version_base=None)
def main(cfg: DictConfig) -> None:
    run(cfg)


if __name__ == "__main__":
    main()
