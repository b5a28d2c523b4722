"""``dotloc-eval-tracks`` / ``python src/eval_tracks.py``: score point tracks (conf/eval_tracks.yaml)."""

from __future__ import annotations

from omegaconf import DictConfig

from dotloc.cli import hydra_entry, run_task


@hydra_entry("eval_tracks")
def main(cfg: DictConfig) -> float:
    """Score; prints the summary and returns HOTA (what Hydra sweepers optimise)."""

    def task():
        # after the option check: trackeval and torch are slow to import
        from dotloc.tracking.eval_task import format_summary, run_eval_tracks

        report, paths = run_eval_tracks(cfg)
        return report, paths, format_summary(report)

    report, paths, text = run_task(task)
    print(text)
    print(f"outputs in {paths['metrics_json'].parent}")
    return float(report.metrics["hota"])
