"""``ckpt=``: a checkpoint file, a run directory (its best checkpoint), ``latest`` (the newest
finished run under the log folder) or a glob matching one file; clear errors otherwise."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

import dotloc
from dotloc.checkpoint import save_model_checkpoint
from dotloc.checkpoint_path import checkpoint_option, resolve_checkpoint
from dotloc.cli import run_task
from dotloc.errors import CheckpointError


def _run(root: Path, *, best: str | None = "best-epoch003.ckpt", last: bool = True,
         status: str = "finished", finished: str = "2026-01-01T10:00:00",
         recorded: str | None = None) -> Path:
    """A run folder with empty checkpoint files and a run.json (``recorded``: its best_ckpt)."""
    folder = root / "checkpoints"
    folder.mkdir(parents=True)
    if best:
        (folder / best).write_bytes(b"best")
    if last:
        (folder / "last.ckpt").write_bytes(b"last")
    record = {"status": status, "finished": finished}
    if best:
        record["best_ckpt"] = recorded or str(folder / best)
    (root / "run.json").write_text(json.dumps(record))
    return root


def test_a_file_is_itself(tmp_path):
    path = tmp_path / "model.ckpt"
    path.write_bytes(b"x")
    assert resolve_checkpoint(str(path)) == path


def test_a_run_directory_gives_its_recorded_best_checkpoint(tmp_path):
    run = _run(tmp_path / "run")
    assert resolve_checkpoint(run) == run / "checkpoints" / "best-epoch003.ckpt"
    assert resolve_checkpoint(run / "checkpoints") == run / "checkpoints" / "best-epoch003.ckpt"


def test_a_copied_run_reads_its_own_checkpoint_not_the_original(tmp_path):
    original = _run(tmp_path / "original")
    copy = _run(tmp_path / "copy", recorded=str(original / "checkpoints" / "best-epoch003.ckpt"))
    assert resolve_checkpoint(copy) == copy / "checkpoints" / "best-epoch003.ckpt"


def test_without_a_record_the_one_best_file_then_last(tmp_path):
    run = _run(tmp_path / "run", best="best-epoch007.ckpt")
    (run / "run.json").unlink()
    assert resolve_checkpoint(run).name == "best-epoch007.ckpt"
    only_last = _run(tmp_path / "crashed", best=None, status="failed")
    assert resolve_checkpoint(only_last) == only_last / "checkpoints" / "last.ckpt"


def test_two_best_files_and_no_record_are_refused_by_name(tmp_path):
    run = _run(tmp_path / "run")
    (run / "run.json").unlink()
    (run / "checkpoints" / "best-epoch009.ckpt").write_bytes(b"x")
    with pytest.raises(CheckpointError, match=r"holds 2 best checkpoints \(best-epoch003.ckpt, best-epoch009"):
        resolve_checkpoint(run)


def test_a_folder_without_checkpoints_says_what_was_looked_for(tmp_path):
    with pytest.raises(CheckpointError, match=r"no checkpoint found \(looked for run.json's best_ckpt, .*best-\*\.ckpt and .*last\.ckpt\)"):
        resolve_checkpoint(tmp_path)


def test_a_missing_path_is_named_with_what_ckpt_takes(tmp_path):
    with pytest.raises(CheckpointError, match=r"ckpt=.*nothing\.ckpt: .* does not exist\. Pass a checkpoint file, a training run's directory"):
        resolve_checkpoint(tmp_path / "nothing.ckpt")


def test_a_glob_matching_one_file_is_expanded(tmp_path):
    run = _run(tmp_path / "run")
    assert resolve_checkpoint(f"{run}/checkpoints/best-*.ckpt") == run / "checkpoints" / "best-epoch003.ckpt"
    assert resolve_checkpoint(f"{tmp_path}/r?n") == run / "checkpoints" / "best-epoch003.ckpt"


def test_a_glob_matching_none_or_several_is_refused_with_a_hint(tmp_path):
    run = _run(tmp_path / "run")
    with pytest.raises(CheckpointError, match=r"no file matches this pattern \(no shell expands"):
        resolve_checkpoint(f"{run}/checkpoints/epoch-*.ckpt")
    with pytest.raises(CheckpointError, match=r"matches 2 paths .*best-epoch003.ckpt.*last.ckpt.*pass the run directory"):
        resolve_checkpoint(f"{run}/checkpoints/*.ckpt")


def test_latest_is_the_newest_finished_run(tmp_path):
    logs = tmp_path / "logs"
    _run(logs / "train" / "runs" / "2026-01-01_10-00-00", finished="2026-01-01T10:30:00")
    newest = _run(logs / "train" / "multiruns" / "2026-01-02_09-00-00" / "0",
                  finished="2026-01-02T09:30:00")
    _run(logs / "train" / "runs" / "2026-01-03_08-00-00", status="running", finished="")
    _run(logs / "train" / "runs" / "2026-01-03_09-00-00", status="failed", finished="")
    assert resolve_checkpoint("latest", logs) == newest / "checkpoints" / "best-epoch003.ckpt"


def test_latest_without_a_finished_run_says_so(tmp_path):
    _run(tmp_path / "logs" / "train" / "runs" / "a", status="failed")
    with pytest.raises(CheckpointError, match=r"ckpt=latest: no finished training run under .*logs"):
        resolve_checkpoint("latest", tmp_path / "logs")
    with pytest.raises(CheckpointError, match="no finished training run"):
        resolve_checkpoint("latest", tmp_path / "absent")


def test_the_config_option_reads_latest_in_paths_log_dir(tmp_path, monkeypatch):
    run = _run(tmp_path / "logs" / "train" / "runs" / "a")
    cfg = OmegaConf.create({"ckpt": "latest", "paths": {"log_dir": str(tmp_path / "logs")}})
    assert checkpoint_option(cfg) == run / "checkpoints" / "best-epoch003.ckpt"
    assert checkpoint_option(OmegaConf.create({"ckpt": None})) is None
    assert checkpoint_option({"ckpt": ""}) is None
    monkeypatch.setenv("DOTLOC_LOGS", str(tmp_path / "logs"))
    assert checkpoint_option({"ckpt": "latest"}) == run / "checkpoints" / "best-epoch003.ckpt"


def test_a_bad_ckpt_ends_with_exit_status_2_and_the_message(tmp_path, capsys):
    cfg = OmegaConf.create({"ckpt": f"{tmp_path}/run/checkpoints/best-*.ckpt"})
    with pytest.raises(SystemExit) as exit_:
        run_task(lambda: checkpoint_option(cfg))
    assert exit_.value.code == 2
    assert "no file matches this pattern" in capsys.readouterr().err


def test_predict_and_track_load_the_best_checkpoint_of_a_run_directory(tmp_path):
    from dotloc.inference.predict_task import detector_from_config

    run = _run(tmp_path / "run", best=None, last=False)
    torch.manual_seed(0)
    model = dotloc.build_model("resnet18", stem="pd", factor=4)
    best = run / "checkpoints" / "best-epoch001.ckpt"
    save_model_checkpoint(best, model, {"mean": [0.4] * 3, "std": [0.2] * 3})
    os.utime(best, (time.time(), time.time()))
    _, info = detector_from_config(OmegaConf.create({"ckpt": str(run), "device": "cpu"}))
    assert info["kind"] == "checkpoint" and info["path"] == str(best)
