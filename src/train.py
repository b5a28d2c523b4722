"""Train a Dot localisation model.

    python src/train.py experiment=quickstart              # synthetic data, CPU, minutes
    python src/train.py encoder=mit_b2 loss=pdl pd=true    # the paper's model
    python src/train.py encoder=resnet50 loss=mse pd=false data=upcount data.root=/datasets/UP-COUNT
    python src/train.py resume=logs/train/runs/<date>_<time>   # continue a killed run

Every ``trainer.*`` key is a Lightning Trainer argument (``trainer.max_epochs=3``,
``trainer.fast_dev_run=true``); see conf/train.yaml for the rest.
"""

from __future__ import annotations

import hydra
from omegaconf import DictConfig

from dotloc.cli import run_task


@hydra.main(version_base="1.3", config_path="../conf", config_name="train")
def main(cfg: DictConfig) -> float | None:
    """Entry point; returns the test L-mAP (what Hydra sweepers optimise)."""

    def task() -> dict:
        # imported after run_task's option check: a bad override is refused before torch loads
        from dotloc.training.train_task import train

        return train(cfg)

    metrics = run_task(task)
    return metrics.get("lmap") if metrics else None


if __name__ == "__main__":
    main()
