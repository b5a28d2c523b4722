"""A run's records belong to the program that wrote them: every program refuses a run
directory or ``out=`` holding another run's records (unless ``overwrite=true``), before Hydra
writes its ``.hydra/`` there; an unwritable run directory or log folder ends with status 2."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import pytest

from dotloc.errors import ConfigError, RunDirError
from dotloc.run_ownership import check_before_hydra, records_in

from .conftest import run

#: What a finished training run holds, file -> content (``.hydra/`` is Hydra's record of it).
TRAINING_RUN = {
    "run.json": '{"status": "finished"}\n',
    "metrics.json": '{"lmap": 0.5}\n',
    "config.yaml": "seed: 1\n",
    ".hydra/config.yaml": "seed: 1\n",
    ".hydra/hydra.yaml": "hydra:\n  job:\n    config_name: train\n",
}


def training_run(folder: Path) -> Path:
    """``folder`` holding :data:`TRAINING_RUN`."""
    for name, text in TRAINING_RUN.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_text(text)
    return folder


def unchanged(folder: Path) -> bool:
    """Whether ``folder`` holds exactly :data:`TRAINING_RUN`, nothing added or replaced."""
    files = {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()}
    return files == set(TRAINING_RUN) and all(
        (folder / name).read_text() == text for name, text in TRAINING_RUN.items()
    )


#: Per program: its script, arguments pointing it at the run {run}, and the refusal.
CASES = [
    ("train.py", ["hydra.run.dir={run}"], "is not empty (it holds config.yaml, metrics.json"),
    ("eval.py", ["baseline=blob", "hydra.run.dir={run}"], "holds the records of a train run"),
    ("predict.py", ["baseline=blob", "input=a.jpg", "hydra.run.dir={run}"], "holds the records"),
    ("predict.py", ["baseline=blob", "input=a.jpg", "out={run}"], "out={run} holds the records"),
    ("track.py", ["input=v.mp4", "detections=simulated", "out={run}"], "out={run} holds the records"),
    ("eval_tracks.py", ["tracks=t", "gt=g", "out={run}"], "out={run} holds the records"),
    ("eval_tracks.py", ["tracks=t", "gt=g", "hydra.run.dir={run}"], "holds the records"),
    ("export.py", ["ckpt=m.ckpt", "out={run}/metrics.json"], "out={run}/metrics.json exists"),
]


@pytest.mark.parametrize(("script", "args", "message"), CASES)
def test_every_program_refuses_another_runs_records_before_hydra_writes(
    tmp_path, script, args, message
) -> None:
    folder = training_run(tmp_path / "run")
    result = run(script, [a.format(run=folder) for a in args], timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    assert message.format(run=folder) in result.stderr and "Traceback" not in result.stderr
    assert unchanged(folder)  # .hydra/ and every record as they were


def test_overwrite_true_lets_a_program_replace_them_a_training_never(tmp_path) -> None:
    folder = training_run(tmp_path / "run")
    with pytest.raises(RunDirError, match="holds the records of a train run"):
        check_before_hydra("eval", ["baseline=blob", f"hydra.run.dir={folder}"])
    check_before_hydra("eval", ["baseline=blob", f"hydra.run.dir={folder}", "overwrite=true"])
    with pytest.raises(RunDirError, match="a new training needs a directory of its own"):
        check_before_hydra("train", [f"hydra.run.dir={folder}", "overwrite=true"])
    check_before_hydra("train", [f"resume={folder}"])  # its own run: resumed
    check_before_hydra("export", ["ckpt=m.ckpt", f"out={folder / 'model.onnx'}"])
    (folder / "model.onnx").write_bytes(b"onnx")  # an earlier export is replaced
    check_before_hydra("export", ["ckpt=m.ckpt", f"out={folder / 'model.onnx'}"])
    # sweeps, --help and --cfg write nothing here
    check_before_hydra("eval", ["-m", f"hydra.run.dir={folder}"])
    check_before_hydra("eval", ["--cfg", "job", f"hydra.run.dir={folder}"])


def test_a_folder_with_only_hydras_files_counts_as_unused(tmp_path) -> None:
    folder = tmp_path / "run"
    (folder / ".hydra").mkdir(parents=True)
    (folder / "train.log").write_text("")
    assert records_in(folder) == []
    check_before_hydra("train", [f"hydra.run.dir={folder}"])
    check_before_hydra("eval", [f"hydra.run.dir={folder}"])


def test_a_busy_run_is_refused_before_hydra_rewrites_its_record(tmp_path) -> None:
    folder = training_run(tmp_path / "run")
    (folder / "checkpoints").mkdir()
    lock = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT)
    os.write(lock, b"4242\n")
    fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # as a running training holds it
    try:
        result = run("train.py", [f"resume={folder}"], timeout=120)
    finally:
        os.close(lock)
    assert result.returncode == 2, result.stderr[-2000:]
    assert f"error: {folder} is in use: another training (process 4242)" in result.stderr
    assert (folder / ".hydra" / "config.yaml").read_text() == TRAINING_RUN[".hydra/config.yaml"]


@pytest.mark.parametrize(
    ("script", "args"),
    [
        ("train.py", ["paths.log_dir={file}/logs"]),
        ("eval.py", ["baseline=blob", "hydra.run.dir={file}/run"]),
        ("predict.py", ["baseline=blob", "input=a.jpg", "paths.log_dir={file}"]),
        ("track.py", ["input=v.mp4", "hydra.run.dir={file}"]),
        ("eval_tracks.py", ["tracks=t", "gt=g", "paths.log_dir={file}/logs"]),
    ],
)
def test_a_run_directory_or_log_folder_that_is_a_file_ends_with_status_2(
    tmp_path, script, args
) -> None:
    file = tmp_path / "taken"
    file.write_text("keep me\n")
    result = run(script, [a.format(file=file) for a in args], timeout=120)
    assert result.returncode == 2, result.stderr[-2000:]
    assert f"{file} is a file, not a folder" in result.stderr and "Traceback" not in result.stderr
    assert file.read_text() == "keep me\n"


def test_an_unwritable_folder_is_named_with_the_reason(tmp_path) -> None:
    # (as root every folder is writable: a folder below /proc cannot be created by anyone)
    with pytest.raises(ConfigError, match=r"paths.log_dir=/proc/dotloc-logs: cannot write there"):
        check_before_hydra("train", ["paths.log_dir=/proc/dotloc-logs"])


def test_export_into_a_folder_that_cannot_be_written_ends_with_status_2(tmp_path) -> None:
    file = tmp_path / "taken"
    file.write_text("keep me\n")
    ckpt = tmp_path / "m.ckpt"
    ckpt.write_bytes(b"not read: the folder is checked first")
    for out in (file / "model.onnx", Path("/proc/dotloc/model.onnx")):
        result = run("export.py", [f"ckpt={ckpt}", f"out={out}"], timeout=120)
        assert result.returncode == 2, result.stderr[-2000:]
        assert "error: out=" in result.stderr and "Traceback" not in result.stderr
    assert file.read_text() == "keep me\n"
