"""What training prints: one line per epoch when its output is not a terminal, and a summary
with the run folder, both test scores and the commands that evaluate and use the run."""

from __future__ import annotations

import json
import re
import shlex

import pytest

from dotloc.errors import ConfigError
from dotloc.training.console import EpochLines, data_overrides, training_summary
from tests.conftest import run_script, tiny_overrides

RESULTS = {
    "lmap": 53.974, "ap@10": 60.5, "f1@5": 0.58851, "mae": 3.25,
    "test_held_out": {"lmap": 57.031, "ap@10": 62.0, "f1@5": 0.61, "mae": 2.5},
}


def test_the_summary_names_the_run_both_scores_and_the_commands(tmp_path):
    run = tmp_path / "logs" / "train" / "runs" / "2026-01-01_10-00-00"
    text = training_summary(run, RESULTS, "synthetic", ["paths.data_dir=/d", "data.batch_size=2"])
    lines = text.splitlines()
    assert lines[0] == f"Run folder: {run}"
    assert re.search(r"test \(in-style\)\s+L-mAP 53\.97 %  \(L-AP@10 60\.50 %, F1@5 0\.589 \(0-1\), MAE 3\.25\)", text)
    assert re.search(r"test_held_out\s+L-mAP 57\.03 %", text)
    assert f"python src/eval.py ckpt={run} data=synthetic paths.data_dir=/d\n" in text
    assert "data.batch_size" not in text  # an option of training only
    assert f"python src/eval.py ckpt={run} data=synthetic paths.data_dir=/d data.test_styles=held_out" in text
    assert f"python src/predict.py ckpt={run} input=" in text


def test_a_run_without_held_out_test_or_without_test(tmp_path):
    one = training_summary(tmp_path / "a b", {"lmap": 40.0, "f1@5": 0.5}, "upcount",
                           ["data=upcount", "data.root=/u"])
    assert re.search(r"\n  test\s+L-mAP 40\.00 %", one) and "test_held_out" not in one
    assert f"ckpt={shlex.quote(str(tmp_path / 'a b'))} data=upcount data.root=/u" in one
    assert "not tested" in training_summary(tmp_path, {}, "synthetic")


def test_data_overrides_keep_what_says_which_data():
    assert data_overrides(["+data.x=1", "trainer.max_epochs=3", "data=upcount",
                           "data.num_workers=0", "data.augment.p=0.5", "paths.data_dir=/d",
                           "paths.log_dir=/l"]) == ["data.x=1", "data=upcount", "paths.data_dir=/d"]


def test_epoch_lines_refuse_a_bad_switch():
    with pytest.raises(ConfigError, match="callbacks.epoch_lines.enabled must be true, false or auto"):
        EpochLines(enabled="sometimes")
    assert EpochLines(enabled=True).active and not EpochLines(enabled=False).active


@pytest.fixture(scope="module")
def piped_run(tiny_data, tmp_path_factory):
    """A tiny two-epoch training with its standard output to a pipe (not a terminal)."""
    run_dir = tmp_path_factory.mktemp("piped") / "run"
    args = [
        *tiny_overrides(tiny_data, run_dir),
        "encoder=resnet18",
        "trainer.max_epochs=2",
        "trainer.limit_train_batches=1",
        "+trainer.limit_val_batches=1",
        f"hydra.run.dir={run_dir}",
    ]
    done = run_script("train.py", args)
    assert done.returncode == 0, done.stderr[-3000:]
    return run_dir, done


def test_a_training_piped_to_a_file_prints_epoch_lines_and_the_summary(piped_run):
    run_dir, done = piped_run
    out = done.stdout
    epochs = re.findall(r"epoch (\d)/2  step (\d+)  loss [\d.]+  val/lmap [\d.]+  time \d:\d\d:\d\d", out)
    assert [e[0] for e in epochs] == ["1", "2"], out[-3000:]
    assert f"Run folder: {run_dir}\n" in out
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert re.search(rf"test \(in-style\)\s+L-mAP {metrics['lmap']:.2f} %", out), out[-2000:]
    held = metrics["test_held_out"]["lmap"]
    assert re.search(rf"test_held_out\s+L-mAP {held:.2f} %", out), out[-2000:]
    # every log line once: Lightning's own lines are not repeated on stdout
    console = out + done.stderr
    assert console.count("`Trainer.fit` stopped") == 1, console[-3000:]


@pytest.mark.slow
def test_the_printed_eval_command_evaluates_the_run(piped_run, tmp_path):
    run_dir, done = piped_run
    command = next(line for line in done.stdout.splitlines() if line.startswith("Evaluate it:"))
    eval_args = shlex.split(command.split("python src/eval.py", 1)[1])
    assert eval_args[0] == f"ckpt={run_dir}"
    evaluated = run_script("eval.py", [*eval_args, "progress=false", "data.num_workers=0",
                                       f"hydra.run.dir={tmp_path / 'eval'}"])
    assert evaluated.returncode == 0, evaluated.stderr[-3000:]
    again = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    trained = json.loads((run_dir / "metrics.json").read_text())
    assert again["lmap"] == pytest.approx(trained["lmap"], abs=1e-6)
