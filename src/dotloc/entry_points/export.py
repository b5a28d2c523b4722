"""``dotloc-export`` / ``python src/export.py``: a checkpoint to ONNX (conf/export.yaml)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("export")
def main(cfg: DictConfig) -> Path:
    """Export; returns the path written."""

    def task() -> Path:
        from dotloc.inference.export_task import run_export  # after the option check: torch

        return run_export(cfg)

    return run_task(task)
