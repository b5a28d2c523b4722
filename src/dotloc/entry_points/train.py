"""``dotloc-train`` / ``python src/train.py``: train a Dot localisation model (conf/train.yaml)."""

from __future__ import annotations

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("train")
def main(cfg: DictConfig) -> float | None:
    """Train and test; returns the test L-mAP (what Hydra sweepers optimise)."""

    def task() -> dict:
        from dotloc.training.train_task import train  # after the option check: torch is slow

        return train(cfg)

    metrics = run_task(task)
    from dotloc.training.console import print_summary  # loaded with training (Lightning)

    print_summary(cfg, metrics or {})
    return metrics.get("lmap") if metrics else None
