"""``dotloc-convert`` / ``python src/convert.py``: a published checkpoint to a dotloc one
(conf/convert.yaml)."""

from __future__ import annotations

from typing import Any

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("convert")
def main(cfg: DictConfig) -> dict[str, Any]:
    """Convert; returns what was written."""

    def task() -> dict[str, Any]:
        from dotloc.inference.convert_task import run_convert  # after the option check: torch

        return run_convert(cfg)

    return run_task(task)
