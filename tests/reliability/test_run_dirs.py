"""Run directories and their records: nothing of a run is lost or mixed up.

- ``resume=`` on a copy of a run writes into the copy only, whatever absolute paths the copied
  config.yaml and checkpoint hold;
- a resume that fails (a bad override, or an error in training) leaves a finished run's record
  unchanged;
- one training per run directory (a lock), and a new training only into an unused one;
- ``resume=`` takes value overrides such as ``test=false``;
- a full disk while training is named as such (the file, its size, the space left);
- the run browser skips a corrupt run.json with a warning naming it.
"""

from __future__ import annotations

import csv
import errno
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

from dotloc.cli import run_task
from dotloc.diskspace import disk_full_cause, disk_full_message, naming_disk_full
from dotloc.errors import ConfigError, DataError, DiskFullError, RunDirError
from dotloc.reporting.runs import RunRecordWarning, find_runs
from dotloc.training import train_task as pipeline
from dotloc.training.run_dir import check_new_run_dir, is_first_process
from dotloc.training.train_task import load_resume_config, train

from .conftest import compose_train, run, train_overrides

#: Entries that Hydra (or the run-directory lock) writes into a run directory at every start.
START_FILES = (".hydra", ".lock", "train.log")


def snapshot(folder: Path) -> dict[str, str]:
    """Every file below ``folder`` (but Hydra's and the lock) -> the SHA-1 of its bytes."""
    return {
        str(p.relative_to(folder)): hashlib.sha1(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.relative_to(folder).parts[0] not in START_FILES
    }


def epochs_of(run_dir: Path) -> list[int]:
    return [json.loads(line)["epoch"] for line in (run_dir / "epochs.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def finished_run(reliability_data, tmp_path_factory) -> Path:
    """A finished one-epoch training (trained once per module; tests work on copies)."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        run_dir = tmp_path_factory.mktemp("finished") / "run"
        train(compose_train(train_overrides(reliability_data, run_dir, epochs=1), run_dir))
    finally:
        torch.set_num_threads(threads)
    assert json.loads((run_dir / "run.json").read_text())["status"] == "finished"
    return run_dir


def resume_with(monkeypatch, *overrides: str) -> None:
    """Make ``train(resume=...)`` see ``overrides`` as its command line's."""
    monkeypatch.setattr(pipeline, "_command_line_overrides", lambda: list(overrides))


# ---- item 1: resume on a copy ------------------------------------------------------------


def test_resume_of_a_copied_run_writes_only_into_the_copy(
    finished_run, tmp_path, monkeypatch, one_thread
) -> None:
    original = snapshot(finished_run)
    copy = Path(shutil.copytree(finished_run, tmp_path / "copy"))
    saved = OmegaConf.load(copy / "config.yaml")
    assert saved.callbacks.model_checkpoint.dirpath == str(finished_run / "checkpoints")

    resume_with(monkeypatch, "trainer.max_epochs=2")
    train(OmegaConf.create({"resume": str(copy)}))

    assert snapshot(finished_run) == original  # not one byte of the original changed
    steps = torch.load(finished_run / "checkpoints" / "last.ckpt", weights_only=True)["global_step"]
    assert torch.load(copy / "checkpoints" / "last.ckpt", weights_only=True)["global_step"] == 2 * steps
    assert epochs_of(copy) == [0, 1]
    record = json.loads((copy / "run.json").read_text())
    assert record["status"] == "finished" and record["resumed"] is True
    assert record["run_dir"] == str(copy)
    for key in ("best_ckpt", "last_ckpt"):
        assert Path(record[key]).parent == copy / "checkpoints" and Path(record[key]).is_file()
    rows = list(csv.DictReader((copy / "csv" / "metrics.csv").read_text().splitlines()))
    # the resumed epoch was logged in the copy, after the first one's rows (Lightning's CSVLogger
    # alone deletes the metrics.csv it finds)
    assert {"0", "1"} <= {row["epoch"] for row in rows}
    assert (copy / "config.yaml").read_text() == (finished_run / "config.yaml").read_text()


def test_resume_refuses_an_output_folder_outside_the_run(tmp_path) -> None:
    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    (run_dir / "checkpoints" / "last.ckpt").write_bytes(b"")
    config = {
        "paths": {"output_dir": str(tmp_path / "created_here")},
        "trainer": {"default_root_dir": str(tmp_path / "created_here")},
        "callbacks": {"model_checkpoint": {"dirpath": str(tmp_path / "created_here/checkpoints")}},
        "logger": {"csv": {"save_dir": "/somewhere/else"}},
    }
    OmegaConf.save(OmegaConf.create(config), run_dir / "config.yaml")
    with pytest.raises(ConfigError, match=r"logger.csv.save_dir=/somewhere/else lies outside the run"):
        load_resume_config(OmegaConf.create({"resume": str(run_dir)}), overrides=[])
    resumed, _ = load_resume_config(
        OmegaConf.create({"resume": str(run_dir)}), overrides=[f"logger.csv.save_dir={run_dir}"]
    )
    assert resumed.trainer.default_root_dir == str(run_dir)
    assert resumed.callbacks.model_checkpoint.dirpath == str(run_dir / "checkpoints")


# ---- item 2: a failed resume never overwrites a finished run's record ----------------------


def test_a_bad_override_on_resume_leaves_the_finished_run_untouched(finished_run, tmp_path) -> None:
    copy = Path(shutil.copytree(finished_run, tmp_path / "copy"))
    before = snapshot(copy)
    result = run("train.py", [f"resume={copy}", "trainer.max_epochs=abc"], timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    assert "error: trainer.max_epochs=abc: expected an integer >= -1" in result.stderr
    assert "Traceback" not in result.stderr
    assert snapshot(copy) == before


def test_a_resume_failing_in_training_keeps_the_finished_record(
    finished_run, reliability_data, tmp_path, monkeypatch, one_thread
) -> None:
    data = Path(shutil.copytree(reliability_data / "synthetic", tmp_path / "data" / "synthetic"))
    sequence = (data / "val.txt").read_text().split()[0]
    label = min((data / "labels" / sequence).glob("*.txt"))
    label.write_text("12.5 oops\n")  # read by the sanity check, after the run has started
    copy = Path(shutil.copytree(finished_run, tmp_path / "copy"))
    before = json.loads((copy / "run.json").read_text())

    resume_with(monkeypatch, "trainer.max_epochs=2", f"data.root={data}")
    with pytest.raises(DataError, match=rf"{label.name}, line 1"):
        train(OmegaConf.create({"resume": str(copy)}))

    after = json.loads((copy / "run.json").read_text())
    attempt = after.pop("last_attempt")
    assert after == before  # status finished, test metrics and all, unchanged
    assert attempt["status"] == "failed" and label.name in attempt["error"]
    assert (copy / "metrics.json").read_text() == (finished_run / "metrics.json").read_text()


# ---- item 4: one training per directory ----------------------------------------------------


def test_a_new_training_into_a_finished_runs_directory_is_refused(
    finished_run, reliability_data, tmp_path, one_thread
) -> None:
    copy = Path(shutil.copytree(finished_run, tmp_path / "run"))
    before = snapshot(copy)
    cfg = compose_train([*train_overrides(reliability_data, copy), "seed=7"], copy)
    with pytest.raises(
        RunDirError, match=rf"{copy} is not empty \(it holds .*run\.json.*\).*resume={copy}"
    ):
        train(cfg)
    assert snapshot(copy) == before


HOLD_LOCK = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, str(os.getpid()).encode())
print("locked", flush=True)
time.sleep(120)
"""


def test_two_trainings_cannot_share_a_run_directory(reliability_data, tmp_path, one_thread) -> None:
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    holder = subprocess.Popen(  # a training holding the directory's lock (fcntl.flock)
        [sys.executable, "-c", HOLD_LOCK, str(run_dir / ".lock")],
        stdout=subprocess.PIPE,
    )
    try:
        assert holder.stdout.readline().strip() == b"locked"
        cfg = compose_train(train_overrides(reliability_data, run_dir, epochs=1), run_dir)
        with pytest.raises(
            RunDirError, match=rf"{run_dir} is in use: another training \(process {holder.pid}\)"
        ):
            train(cfg)
        assert sorted(p.name for p in run_dir.iterdir()) == [".lock"]
    finally:
        holder.kill()
        holder.wait()
    # the kernel drops the lock of a killed process: no stale lock to clean up by hand
    train(cfg)
    assert json.loads((run_dir / "run.json").read_text())["status"] == "finished"


def test_a_run_directory_with_only_hydras_files_counts_as_unused(tmp_path, monkeypatch) -> None:
    run_dir = tmp_path / "run"
    (run_dir / ".hydra").mkdir(parents=True)
    (run_dir / ".hydra" / "config.yaml").write_text("{}\n")
    (run_dir / "train.log").write_text("")
    (run_dir / ".lock").write_text("")
    check_new_run_dir(run_dir)
    (run_dir / "epochs.jsonl").write_text("")
    with pytest.raises(RunDirError, match=r"it holds epochs\.jsonl\)"):
        check_new_run_dir(run_dir)
    assert is_first_process()
    monkeypatch.setenv("LOCAL_RANK", "1")  # a DDP worker uses its rank 0's directory and lock
    assert not is_first_process()
    monkeypatch.setenv("LOCAL_RANK", "0")
    monkeypatch.setenv("NODE_RANK", "1")
    assert not is_first_process()


# ---- item 21: value overrides with resume= -------------------------------------------------


def test_resume_takes_value_overrides_and_refuses_groups_and_network_changes(tmp_path) -> None:
    run_dir = tmp_path / "run"
    (run_dir / "checkpoints").mkdir(parents=True)
    (run_dir / "checkpoints" / "last.ckpt").write_bytes(b"")
    saved = {
        "paths": {"output_dir": str(run_dir)},
        "test": True,
        "seed": 1,
        "pd": True,
        "encoder": {"name": "mit_b0"},
        "model": {"factor": 4},
        "trainer": {"max_epochs": 1},
    }
    OmegaConf.save(OmegaConf.create(saved), run_dir / "config.yaml")
    cfg = OmegaConf.create({"resume": str(run_dir)})
    resumed, _ = load_resume_config(cfg, overrides=["test=false", "seed=3", "trainer.max_epochs=4"])
    assert resumed.test is False and resumed.seed == 3 and resumed.trainer.max_epochs == 4
    for group in ("encoder=resnet50", "test_data=dronecrowd", "trainer=ddp", "experiment=paper"):
        with pytest.raises(ConfigError, match=rf"not the group choices \['{group}'\]"):
            load_resume_config(cfg, overrides=[group])
    for change in ("pd=false", "model.factor=8", "encoder.name=resnet18"):
        with pytest.raises(ConfigError, match=r"would change the network that last.ckpt holds"):
            load_resume_config(cfg, overrides=[change])


# ---- item 18: a full disk ------------------------------------------------------------------


def test_a_full_disk_while_saving_a_checkpoint_is_named(
    reliability_data, tmp_path, monkeypatch, one_thread, capsys
) -> None:
    def save_onto_a_full_disk(obj, path) -> None:  # what torch.save meets on a full disk
        with open("/dev/full", "wb") as handle:
            torch.save(obj, handle)

    monkeypatch.setattr(pipeline, "atomic_torch_save", save_onto_a_full_disk)
    run_dir = tmp_path / "run"
    cfg = compose_train(train_overrides(reliability_data, run_dir, epochs=1), run_dir)
    with pytest.raises(SystemExit) as info:
        run_task(lambda: train(cfg))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "unexpected pos" not in err
    checkpoints = run_dir / "checkpoints"
    assert err.startswith(f"error: Writing {checkpoints}/")
    assert "MB) failed: the disk is full (No space left on device); " in err
    assert f"free on the filesystem of {checkpoints}. Free some space" in err
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "failed" and record["error"].startswith("DiskFullError: Writing")


def test_naming_disk_full_finds_the_cause_and_passes_other_errors(tmp_path) -> None:
    target = tmp_path / "out.bin"
    with (
        pytest.raises(DiskFullError) as info,
        naming_disk_full(target, needed_bytes=2_500_000, hint="Set out= elsewhere."),
        open("/dev/full", "wb") as handle,  # a real ENOSPC from the kernel
    ):
        handle.write(b"x" * 10)
    message = str(info.value)
    assert message.startswith(f"Writing {target} (2.5 MB) failed: the disk is full")
    assert message.endswith("Set out= elsewhere.") and f"free on the filesystem of {tmp_path}" in message
    assert isinstance(info.value, OSError) and disk_full_cause(info.value).errno == errno.ENOSPC

    quota = OSError(errno.EDQUOT, os.strerror(errno.EDQUOT))
    assert "the disk quota is exceeded" in disk_full_message(target, cause=quota)
    with pytest.raises(PermissionError), naming_disk_full(target):  # not a full disk: unchanged
        raise PermissionError(errno.EACCES, "Permission denied", str(target))
    wrapped = RuntimeError("unexpected pos 704 vs 598")
    wrapped.__context__ = OSError(errno.ENOSPC, "No space left on device")
    assert disk_full_cause(RuntimeError("outer")) is None
    assert disk_full_cause(wrapped).errno == errno.ENOSPC


# ---- item 22: the run browser and a corrupt record -----------------------------------------


def _fake_run(root: Path, name: str, record: str, metrics: str | None = None) -> Path:
    folder = root / name
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(record)
    if metrics is not None:
        (folder / "metrics.json").write_text(metrics)
    return folder


def test_the_run_browser_skips_a_corrupt_record_naming_it(tmp_path) -> None:
    good = json.dumps({"encoder": "resnet18", "loss": "pdl", "status": "finished", "started": "b"})
    _fake_run(tmp_path, "good", good, json.dumps({"lmap": 50.0}))
    broken = _fake_run(tmp_path, "broken", '{"status": "fini')  # cut off while written
    listed = _fake_run(tmp_path, "listed", "[1, 2]")
    no_metrics = _fake_run(tmp_path, "no_metrics", good.replace('"b"', '"a"'), "\x00\x01")

    messages: list[str] = []
    runs = find_runs(tmp_path, warn=messages.append)
    assert sorted(r.path.name for r in runs) == ["good", "no_metrics"]
    assert [r.metrics for r in sorted(runs, key=lambda r: r.path.name)] == [{"lmap": 50.0}, {}]
    assert len(messages) == 3
    assert any(m.startswith(f"{broken / 'run.json'} cannot be read as JSON") for m in messages)
    assert any(m.startswith(f"{listed / 'run.json'} holds a JSON list") for m in messages)
    assert any(m.startswith(f"{no_metrics / 'metrics.json'} cannot be read") for m in messages)
    with pytest.warns(RunRecordWarning, match=r"broken/run.json cannot be read as JSON"):
        find_runs(tmp_path)

    result = run("runs.py", [str(tmp_path), "--sort", "test_lmap"], timeout=60)
    assert result.returncode == 0, result.stderr
    assert "2 runs under" in result.stdout
    assert f"warning: {broken / 'run.json'} cannot be read as JSON" in result.stderr
