"""SIGTERM (a time limit, a preemption) and SIGINT (Ctrl+C) end a training with the shell's
status for the signal (143, 130), run.json ``status: interrupted`` naming the signal, and a
message naming the resume command; ``resume=`` then clears the old error. Real signals, sent
to ``src/train.py`` running in a subprocess once its first epoch has ended."""

from __future__ import annotations

import json
import os
import signal
import time
from pathlib import Path

import pytest

from .conftest import run, start, train_overrides


def _epochs(run_dir: Path) -> int:
    path = run_dir / "epochs.jsonl"
    return len(path.read_text().splitlines()) if path.is_file() else 0


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_ends_training_with_its_status_and_resume_clears_it(
    reliability_data, tmp_path, signum, status
) -> None:
    run_dir = tmp_path / "run"
    log = tmp_path / "train.log"
    args = [*train_overrides(reliability_data, run_dir, epochs=50), f"hydra.run.dir={run_dir}"]
    process = start("train.py", args, log)
    deadline = time.monotonic() + 240
    try:
        while _epochs(run_dir) < 1 or not (run_dir / "checkpoints" / "last.ckpt").is_file():
            assert process.poll() is None, log.read_text()[-3000:]
            assert time.monotonic() < deadline, "the first epoch never ended"
            time.sleep(0.05)
        os.kill(process.pid, signum)
        assert process.wait(timeout=120) == status, log.read_text()[-3000:]
    finally:
        process.kill()
        process.wait()
    name = signal.Signals(signum).name
    output = log.read_text()
    assert f"error: training interrupted by {name}" in output and f"resume={run_dir}" in output
    assert "Traceback" not in output
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "interrupted" and record["signal"] == name
    assert name in record["error"]
    if signum != signal.SIGTERM:
        return
    done = record["epochs"]
    resumed = run("train.py", [f"resume={run_dir}", f"trainer.max_epochs={done + 1}"])
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    record = json.loads((run_dir / "run.json").read_text())
    assert record["status"] == "finished" and record["resumed"] is True
    assert "error" not in record and "signal" not in record
