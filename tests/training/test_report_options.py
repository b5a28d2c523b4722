"""runs.py report's options: --budgets (would fewer epochs order the rows as the full runs
do?), --stage test_held_out, and paired differences between rows with different seeds."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from dotloc.entry_points.runs import main
from dotloc.errors import ConfigError
from dotloc.reporting.epoch_budget import ALL, best_within, budget_lines, order
from dotloc.reporting.runs import find_runs, seed_rows


def _run(root: Path, name: str, loss: str, seed: int, curve: list[float], test: float) -> None:
    run = root / name
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(yaml.safe_dump({"seed": seed, "loss": {"name": loss}, "pd": True}))
    (run / "run.json").write_text(json.dumps({"status": "finished", "seed": seed, "loss": loss, "pd": True}))
    (run / "metrics.json").write_text(json.dumps({"lmap": test}))
    (run / "epochs.jsonl").write_text("".join(json.dumps({"epoch": e, "val/lmap": v}) + "\n" for e, v in enumerate(curve)))


def _grid(root: Path) -> None:
    # pdl ends ahead on both seeds; within 2 epochs mse still leads on seed 1 (12 > 5), and
    # after 1 epoch every run is at 0 (a tie: no order)
    _run(root, "pdl_1", "pdl", 1, [0.0, 5.0, 30.0, 50.0], 52.0)
    _run(root, "pdl_2", "pdl", 2, [0.0, 20.0, 40.0, 45.0], 47.0)
    _run(root, "mse_1", "mse", 1, [0.0, 12.0, 20.0, 30.0], 31.0)
    _run(root, "mse_2", "mse", 2, [0.0, 14.0, 25.0, 35.0], 33.0)


def test_best_within_and_order_by_hand() -> None:
    rows = [{"epoch": 0, "val/lmap": 3.0}, {"epoch": 1}, {"epoch": 2, "val/lmap": 9.0}, {"epoch": 3, "val/lmap": 1.0}]
    assert best_within(rows, 1) == 3.0 and best_within(rows, 2) == 3.0 and best_within(rows, 3) == 9.0
    assert best_within(rows, 100) == 9.0  # a run that stopped earlier gives its best
    assert math.isnan(best_within([{"epoch": 0}], 5))
    assert order([1.0, 5.0, 3.0]) == (1, 2, 0)
    assert order([2.0, 2.0]) is None and order([1.0, math.nan]) is None


def test_budget_lines_count_the_seeds_whose_order_holds(tmp_path) -> None:
    _grid(tmp_path)
    rows = seed_rows(find_runs(tmp_path), metrics=["lmap"])
    lines, finals, seeds = budget_lines([r.runs for r in rows], [1, 2, 3])
    assert seeds == [1, 2]
    by_budget = {line.budget: line for line in lines}
    assert [line.budget for line in lines] == [1, 2, 3, ALL]
    assert by_budget[1].agree == 0  # all at 0
    assert by_budget[2].agree == 1  # seed 2 only (20 > 14)
    assert by_budget[3].agree == 2 and by_budget[ALL].agree == 2
    labels = [r.runs[0].config["loss"]["name"] for r in rows]
    pdl = labels.index("pdl")
    assert by_budget[3].scores[pdl].mean == pytest.approx(35.0)  # (30 + 40) / 2
    assert finals[pdl].mean == pytest.approx(49.5)
    # means within 2 epochs: pdl 12.5, mse 13.0 (another order); within 3: 35.0 against 22.5
    assert not by_budget[2].mean_order_agrees and by_budget[3].mean_order_agrees


def test_report_writes_the_budget_table(tmp_path, capsys) -> None:
    _grid(tmp_path / "grid")
    out = tmp_path / "report"
    assert main(["report", str(tmp_path / "grid"), "--budgets", "1,2", "--out", str(out)]) == 0
    text = (out / "epoch_budget.md").read_text()
    assert "| first 1 (best val/lmap) |" in text and "| first 2 (best val/lmap) | " in text
    assert "1 of 2 seeds; means in another order" in text
    assert "| all epochs (best val/lmap) |" in text and "| full runs (test_lmap) |" in text
    assert "budget:" in capsys.readouterr().out  # printed with its path (rich wraps long lines)
    assert "Not valid" not in text
    # a schedule over the run's length makes a shorter run something else: said in the table
    config = tmp_path / "grid" / "mse_2" / "config.yaml"
    config.write_text(yaml.safe_dump({**yaml.safe_load(config.read_text()), "scheduler": {"name": "warmup_cosine"}}))
    assert main(["report", str(tmp_path / "grid"), "--budgets", "1,2", "--ignore", "scheduler", "--out", str(out)]) == 0
    assert "Not valid for these runs:** their schedule (warmup_cosine)" in (out / "epoch_budget.md").read_text()
    assert main(["report", str(tmp_path / "grid"), "--budgets", "ten", "--out", str(out)]) == 2
    assert "--budgets 'ten'" in capsys.readouterr().err


def test_budgets_need_two_rows_and_seeds(tmp_path) -> None:
    _run(tmp_path, "a", "pdl", 1, [1.0], 1.0)
    runs = find_runs(tmp_path)
    with pytest.raises(ConfigError, match="at least two rows"):
        budget_lines([runs], [1])
    with pytest.raises(ConfigError, match="positive epoch counts"):
        budget_lines([runs, runs], [0])
    _run(tmp_path, "b", "pdl", 1, [2.0], 2.0)
    with pytest.raises(ConfigError, match="same seed 1"):
        budget_lines([find_runs(tmp_path), runs], [1])


def test_report_of_the_held_out_stage(tmp_path) -> None:
    from dotloc.evaluation.frames import Frame
    from dotloc.evaluation.frames_file import write_frames

    _grid(tmp_path / "grid")
    run = tmp_path / "grid" / "pdl_1"
    metrics = json.loads((run / "metrics.json").read_text())
    metrics["test_held_out"] = {"lmap": 61.0}
    (run / "metrics.json").write_text(json.dumps(metrics))
    frame = Frame("s", 0, np.array([[5.0, 5.0]]), np.array([[5.0, 5.0, 0.9]]))
    write_frames(run / "test_held_out_frames.npz", [frame])
    (found,) = [r for r in find_runs(tmp_path / "grid") if r.path == run]
    held = found.at_stage("test_held_out")
    assert held.get("test_lmap") == 61.0 and found.get("test_lmap") == 52.0
    assert found.frames() is None and len(held.frames()) == 1
    others = [r for r in find_runs(tmp_path / "grid") if r.path != run]
    with pytest.raises(ConfigError, match="no 'test_held_out' results"):
        others[0].at_stage("test_held_out")
    assert main(["report", str(tmp_path / "grid"), "--stage", "test_held_out", "--out", str(tmp_path / "r")]) == 2


def test_paired_difference_pairs_the_shared_seeds(tmp_path) -> None:
    from dotloc.evaluation.frames import Frame
    from dotloc.evaluation.frames_file import write_frames
    from dotloc.reporting.runs import paired_seeds

    def frames(good: bool) -> list[Frame]:
        out = []
        for k in range(12):
            gt = np.array([[10.0 + 30 * k, 20.0]])
            pred = np.array([[10.0 + 30 * k, 20.0, 0.9]]) if good else np.zeros((0, 3))
            out.append(Frame(f"s{k}", 0, gt, pred))
        return out

    # the reference has seeds 1, 2 (perfect) and 3 (finds nobody); the other row seeds 1, 2 (perfect)
    for name, loss, seed, good in [("ref1", "pdl", 1, True), ("ref2", "pdl", 2, True), ("ref3", "pdl", 3, False),
                                   ("mse1", "mse", 1, True), ("mse2", "mse", 2, True)]:
        _run(tmp_path, name, loss, seed, [1.0], 100.0 if good else 0.0)
        write_frames(tmp_path / name / "test_frames.npz", frames(good))
    runs = find_runs(tmp_path)
    rows = seed_rows(runs, metrics=["lmap"], against="loss=pdl", n_boot=50)
    mse = next(r for r in rows if r.runs[0].config["loss"]["name"] == "mse")
    # pooling all seeds would say +33.3 (100 against the mean of 100, 100, 0): the seeds' spread
    assert mse.vs["d_lmap"] == pytest.approx(0.0) and mse.vs["seeds"] == "1, 2"
    assert (mse.vs["d_lmap_ci_low"], mse.vs["d_lmap_ci_high"]) == (pytest.approx(0.0), pytest.approx(0.0))
    mine, theirs = paired_seeds(mse.runs, next(r for r in rows if r is not mse).runs)
    assert [r.config["seed"] for r in mine] == [r.config["seed"] for r in theirs] == [1, 2]
