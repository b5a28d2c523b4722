"""``dotloc-predict`` / ``python src/predict.py``: locate people in images or a video
(conf/predict.yaml)."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task

#: The summary's entries printed as one JSON line.
BRIEF = ("input", "n_images", "n_points", "n_frames", "counter", "counts", "mean_count")


@hydra_entry("predict")
def main(cfg: DictConfig) -> None:
    """Predict; prints a one-line JSON brief and the output folder."""

    def task() -> dict:
        from dotloc.inference.predict_task import run_predict  # after the option check: torch

        return run_predict(cfg)

    summary = run_task(task)
    print(json.dumps({k: summary[k] for k in BRIEF if k in summary}))
    print(f"outputs in {Path(summary['outputs']['summary_json']).parent}")
