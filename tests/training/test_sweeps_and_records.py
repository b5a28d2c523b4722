"""A tiny multirun sweep, its report, resuming, W&B offline files and the run browser."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

from dotloc.evaluation.frames_file import read_frames
from dotloc.reporting.runs import ablation_table, filter_runs, find_runs, sort_runs

from .conftest import run_script, tiny_overrides

FAST = ["trainer.max_epochs=1", "trainer.limit_train_batches=1", "trainer.limit_val_batches=1", "trainer.limit_test_batches=1"]


def test_multirun_grid_and_report(tiny_data, tmp_path) -> None:
    sweep = tmp_path / "multirun"
    args = [
        "-m", "encoder=resnet18", "loss=pdl,mse", "pd=true", "seed=1,2",
        *tiny_overrides(tiny_data, sweep / "x"), *FAST, f"hydra.sweep.dir={sweep}",
    ]
    result = run_script("train.py", args)
    assert result.returncode == 0, result.stderr[-3000:]
    runs = find_runs(sweep)
    assert len(runs) == 4
    assert {(r.get("loss"), r.get("seed")) for r in runs} == {("pdl", 1), ("pdl", 2), ("mse", 1), ("mse", 2)}
    assert all(r.get("status") == "finished" and r.get("sweep") == "multirun" for r in runs)
    assert all(Path(r.record["best_ckpt"]).is_file() for r in runs)
    assert all((r.path / "test_frames.npz").is_file() for r in runs)
    # keyed by sequence name, as src/eval.py keys its frames.npz, so the two pair up
    test_names = set((tiny_data / "synthetic" / "test.txt").read_text().split())
    frames = read_frames(runs[0].path / "test_frames.npz")
    assert {f.sequence for f in frames} == test_names

    report = run_script("runs.py", ["report", str(sweep), "--out", str(tmp_path / "report"),
                                    "--against", "loss=pdl", "--n-boot", "50"])
    assert report.returncode == 0, report.stderr
    rows = list(csv.DictReader((tmp_path / "report" / "ablation.csv").open()))
    assert len(rows) == 2 and {r["Loss"] for r in rows} == {"PDL", "MSE"}  # seeds grouped
    for row in rows:
        values = [r.metrics["lmap"] for r in runs if r.get("loss").upper() == row["Loss"]]
        assert row["n_seeds"] == "2"
        assert abs(float(row["lmap_mean"]) - sum(values) / 2) < 1e-3
        assert abs(float(row["lmap_std"]) - abs(values[0] - values[1]) / 2**0.5) < 1e-3
        assert float(row["lmap_ci_low"]) <= float(row["lmap_mean"]) <= float(row["lmap_ci_high"])
        assert {"ap@5_mean", "ap@10_mean", "f1@5_mean", "mae_mean", "val_std_last10_mean", "epochs_to_90_mean"} <= set(row)
        assert float(row["epochs_to_90_mean"]) == 1.0  # one epoch trained
    mse, pdl = sorted(rows, key=lambda r: r["Loss"])
    assert pdl["d_lmap"] == "0.0000" and mse["d_lmap"] != ""
    assert abs(float(mse["d_lmap"]) - (float(mse["lmap_mean"]) - float(pdl["lmap_mean"]))) < 1e-3
    md = (tmp_path / "report" / "ablation.md").read_text()
    assert md.count("(n=2)") >= 2 and "reference" in md
    assert (tmp_path / "report" / "table4.md").read_text().count("| resnet18 |") == 2
    png = (tmp_path / "report" / "lap_curves.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"

    bad = run_script("runs.py", ["report", str(sweep), "--out", str(tmp_path / "r2"), "--against", "loss=focal"])
    assert bad.returncode == 2 and "matches no row" in bad.stderr

    listing = run_script("runs.py", [str(sweep), "loss=mse", "--sort", "test_lmap"])
    assert listing.returncode == 0 and "2 runs" in listing.stdout


def test_resume_from_last_checkpoint(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    base = [*tiny_overrides(tiny_data, run_dir), "encoder=resnet18", "trainer.limit_train_batches=2",
            "trainer.limit_val_batches=1", "trainer.limit_test_batches=1"]
    first = run_script("train.py", [*base, "trainer.max_epochs=1", f"hydra.run.dir={run_dir}"])
    assert first.returncode == 0, first.stderr[-3000:]
    assert (run_dir / "checkpoints" / "last.ckpt").is_file()
    second = run_script("train.py", [f"resume={run_dir}", "trainer.max_epochs=2"])
    assert second.returncode == 0, second.stderr[-3000:]
    record = json.loads((run_dir / "run.json").read_text())
    assert record["resumed"] is True and record["status"] == "finished"
    epochs = [json.loads(line)["epoch"] for line in (run_dir / "epochs.jsonl").read_text().splitlines()]
    assert epochs == [0, 1]  # the second invocation trained epoch 1 only
    import torch

    ckpt = torch.load(run_dir / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == 4  # 2 epochs x 2 batches


def test_resume_refuses_group_overrides(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "nothing"
    result = run_script("train.py", [f"resume={run_dir}"])
    assert result.returncode == 2 and "config.yaml" in result.stderr


def test_wandb_writes_offline_run_files_without_network(tiny_data, tmp_path) -> None:
    run_dir = tmp_path / "run"
    env = {k: v for k, v in os.environ.items() if not k.startswith("WANDB_")}
    env["HOME"] = str(tmp_path / "home")  # no ~/.netrc with a W&B key
    args = [*tiny_overrides(tiny_data, run_dir), "logger=wandb", "encoder=resnet18", *FAST, f"hydra.run.dir={run_dir}"]
    import subprocess
    import sys

    from .conftest import ROOT

    result = subprocess.run([sys.executable, str(ROOT / "src" / "train.py"), *args], check=False, cwd=ROOT,
                            capture_output=True, text=True, timeout=600, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    offline = list((run_dir / "wandb").glob("offline-run-*"))
    assert len(offline) == 1
    assert list(offline[0].glob("*.wandb"))
    record = json.loads((run_dir / "run.json").read_text())
    assert "wandb_url" not in record


def test_run_browser_filters_sorts_and_tables(tmp_path) -> None:
    def fake(name: str, encoder: str, loss: str, pd: bool, lmap: float) -> None:
        d = tmp_path / name
        d.mkdir()
        (d / "run.json").write_text(json.dumps({"encoder": encoder, "loss": loss, "pd": pd, "data": "synthetic",
                                                "status": "finished", "started": name}))
        (d / "metrics.json").write_text(json.dumps({"lmap": lmap, "ap": {"10": lmap + 5}}))

    fake("a", "resnet18", "pdl", True, 60.0)
    fake("b", "resnet18", "pdl", True, 64.0)  # a second seed of the same cell
    fake("c", "resnet18", "mse", False, 40.0)
    runs = find_runs(tmp_path)
    assert [r.path.name for r in sort_runs(runs, "test_lmap")] == ["b", "a", "c"]
    assert [r.path.name for r in filter_runs(runs, ["loss=mse"])] == ["c"]
    assert [r.path.name for r in filter_runs(runs, ["pd=true"])] == ["a", "b"] or sorted(
        r.path.name for r in filter_runs(runs, ["pd=true"])) == ["a", "b"]
    header, rows = ablation_table(runs, metrics=("test_lmap", "ap@10"))
    assert header == ["Encoder", "Loss", "PD", "synthetic L-mAP", "synthetic L-AP@10"]
    assert rows == [["resnet18", "MSE", "no", 40.0, 45.0], ["resnet18", "PDL", "yes", 62.0, 67.0]]
    header, rows = ablation_table(runs)  # the registry's reported metrics
    assert header[3:] == [f"synthetic {m}" for m in ("L-mAP", "L-AP@5", "L-AP@10", "F1@5", "MAE")]
    assert rows[0] == ["resnet18", "MSE", "no", 40.0, None, 45.0, None, None]


def test_run_checkpoint_prefers_best_then_last(tmp_path) -> None:
    from dotloc.reporting.runs import Run

    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    last = run_dir / "checkpoints" / "last.ckpt"
    last.write_bytes(b"x")
    moved = "/elsewhere/checkpoints/best-epoch003.ckpt"  # the run directory was moved or copied
    assert Run(run_dir, {"best_ckpt": moved, "last_ckpt": str(last)}).checkpoint == last
    best = run_dir / "checkpoints" / "best-epoch003.ckpt"
    best.write_bytes(b"x")
    assert Run(run_dir, {"best_ckpt": moved}).checkpoint == best
    assert Run(tmp_path / "empty", {}).checkpoint is None


def test_skip_finished_completes_a_sweep_without_retraining(tiny_data, tmp_path) -> None:
    sweep = tmp_path / "grid"
    args = ["-m", "loss=pdl", "seed=1", "skip_finished=true", *tiny_overrides(tiny_data, sweep / "x"), *FAST,
            f"hydra.sweep.dir={sweep}"]
    first = run_script("train.py", args)
    assert first.returncode == 0, first.stderr[-3000:]
    stamps = {p: p.stat().st_mtime_ns for p in sweep.glob("*/checkpoints/best-*.ckpt")}
    assert len(stamps) == 1
    again = run_script("train.py", args)  # the same grid again: the job is skipped
    assert again.returncode == 0, again.stderr[-3000:]
    assert "finished already" in again.stdout + again.stderr
    assert {p: p.stat().st_mtime_ns for p in sweep.glob("*/checkpoints/best-*.ckpt")} == stamps
    other = run_script("train.py", ["-m", "loss=pdl", "seed=3", "skip_finished=true",
                                    *tiny_overrides(tiny_data, sweep / "x"), *FAST, f"hydra.sweep.dir={sweep}"])
    assert other.returncode == 2 and "another configuration" in other.stderr


def _record(root: Path, name: str, metrics: dict, **record) -> Path:
    run = root / name
    run.mkdir(parents=True)
    (run / "run.json").write_text(json.dumps({"encoder": "resnet18", "loss": "pdl", "pd": True, "data": "synthetic",
                                              "status": "finished", "epochs": 40, **record}))
    (run / "metrics.json").write_text(json.dumps(metrics))
    return run


def test_run_browser_without_runs_says_how_to_make_one(tmp_path) -> None:
    result = run_script("runs.py", [], cwd=tmp_path)  # no logs/ here
    assert result.returncode == 0, result.stderr
    assert "No runs yet under logs" in result.stdout
    assert "python src/train.py experiment=quickstart" in result.stdout and not result.stderr
    (tmp_path / "logs").mkdir()  # a log folder without a run record says the same
    assert "No runs yet under logs" in run_script("runs.py", [], cwd=tmp_path).stdout
    typo = run_script("runs.py", [str(tmp_path / "nowhere")], cwd=tmp_path)  # a folder named by hand
    assert typo.returncode == 2 and "No such directory" in typo.stderr and "nowhere" in typo.stderr


def test_run_listing_fits_80_columns_with_the_held_out_score(tmp_path) -> None:
    sweep = tmp_path / "logs" / "train" / "multiruns" / "2026-12-13_10-00-00"
    _record(sweep, "a_very_long_job_name_for_the_listing_0", {"lmap": 52.346, "test_held_out": {"lmap": 61.789}},
            encoder="tu-convnext_tiny", status="interrupted")
    env = {"COLUMNS": "80"}
    one = run_script("runs.py", ["--logs", str(tmp_path / "logs")], env=env)
    assert one.returncode == 0, one.stderr
    lines = one.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "1 run under" in one.stdout and "1 runs" not in one.stdout
    (row,) = [line for line in lines if "52.35" in line]  # the whole run on one line, no wrapping
    assert "61.79" in row and "_0" in row and "…" in row  # held-out column; the name keeps its end
    assert "held-out" in one.stdout
    _record(sweep, "b", {"lmap": 40.0})
    two = run_script("runs.py", ["--logs", str(tmp_path / "logs")], env=env)
    assert "2 runs under" in two.stdout and max(len(line) for line in two.stdout.splitlines()) <= 80
    (row,) = [line for line in two.stdout.splitlines() if "40.00" in line]
    assert row.split()[-2:] == ["-", "finished"]  # no held-out test: a dash


def test_report_leaves_committed_results_untouched(tmp_path, capsys) -> None:
    from dotloc.entry_points.runs import main

    from .conftest import ROOT

    committed = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in ROOT.glob("results/*/report*/*") if p.is_file()}
    assert committed  # the records this guards
    logs = tmp_path / "logs"
    assert main(["report", str(ROOT / "results" / "recipe_v4"), "seed=1", "--logs", str(logs), "--n-boot", "10"]) == 0
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in committed} == committed
    out = logs / "reports" / "recipe_v4"
    assert (out / "ablation.md").read_text().count("(n=1)") >= 3
    assert f"markdown: {out / 'ablation.md'}" in capsys.readouterr().out.replace("\n", "")


def test_default_report_dir_stays_under_the_logs(tmp_path) -> None:
    from dotloc.reporting.report import default_report_dir

    logs = tmp_path / "logs"
    sweep = logs / "train" / "multiruns" / "x"
    sweep.mkdir(parents=True)
    assert default_report_dir(sweep, logs) == sweep / "report"  # a sweep of one's own: beside it
    assert default_report_dir(logs, logs) == logs / "reports" / "latest"
    assert default_report_dir(tmp_path / "results" / "recipe_v4", logs) == logs / "reports" / "recipe_v4"


def test_wrong_typed_metrics_are_named_by_the_report(tmp_path, capsys) -> None:
    from dotloc.entry_points.runs import main
    from dotloc.run_files import metrics_problems

    assert metrics_problems({"mode": "toolkit", "lmap": 50.0, "ap": {"5": 1, "10": None}, "checkpoint": "x"}) == []
    assert metrics_problems({"lmap": "high", "mae": True, "ap": [1, 2], "test_held_out": {"f1@5": [0.5]}}) == [
        "'lmap' is \"high\", not a number", "'mae' is true, not a number",
        "'ap' is [1, 2], not an object of AP per threshold", "'test_held_out.f1@5' is [0.5], not a number",
    ]
    assert metrics_problems({"ap": {"10": "x"}, "test_held_out": 3}) == [
        "'ap.10' is \"x\", not a number", "'test_held_out' is 3, not an object of test metrics"]
    _record(tmp_path, "good", {"lmap": 50.0}, seed=1)
    bad = _record(tmp_path, "bad", {"lmap": "50,1", "ap": {"10": "x"}}, seed=2)
    assert main([str(tmp_path)]) == 0  # the listing still shows both
    assert "2 runs under" in capsys.readouterr().out
    assert main(["report", str(tmp_path), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert f"{bad / 'metrics.json'}: 'lmap' is \"50,1\", not a number; 'ap.10' is \"x\", not a number." in err
    assert "Traceback" not in err and not (tmp_path / "r").exists()
    assert main(["report", str(tmp_path), "seed=1", "--out", str(tmp_path / "r")]) == 0  # filtered out
