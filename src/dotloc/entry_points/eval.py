"""``dotloc-eval`` / ``python src/eval.py``: evaluate a checkpoint, prediction files or the blob
baseline (conf/eval.yaml; the commands of the paper's tables are in src/eval.py)."""

from __future__ import annotations

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("eval")
def main(cfg: DictConfig) -> float:
    """Evaluate; returns the L-mAP (what Hydra sweepers optimise)."""

    def task():
        from dotloc.eval.eval_task import run_eval  # after the option check: torch is slow

        return run_eval(cfg)

    return run_task(task).lmap
