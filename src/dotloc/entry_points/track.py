"""``dotloc-track`` / ``python src/track.py``: track and count people through drone video
(conf/track.yaml)."""

from __future__ import annotations

import json

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("track")
def main(cfg: DictConfig) -> None:
    """Track; prints a one-line JSON brief and the output folder."""

    def task() -> dict:
        from dotloc.track.track_task import run_track  # after the option check: torch

        return run_track(cfg)

    summary = run_task(task)
    brief = {"n_people": summary["n_people"], "sequences": len(summary["sequences"])}
    if "metrics" in summary:
        brief.update({k: summary["metrics"][k] for k in ("hota", "idsw", "tr_mae", "tr_nmae")})
    print(json.dumps(brief))
    print(f"outputs in {summary['out']}")
