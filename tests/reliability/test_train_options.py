"""Training options that contradict each other or the machine are refused before training,
naming the options and what to set instead, with exit status 2 from src/train.py."""

from __future__ import annotations

import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.option_types import check_train_options

from .conftest import compose_train, run, train_overrides


@pytest.fixture
def config(tmp_path):
    def make(*extra: str):
        run_dir = tmp_path / "run"
        return compose_train([*train_overrides(tmp_path / "data", run_dir), *extra], run_dir)

    return make


def test_no_validation_with_a_monitor_is_refused(config) -> None:
    with pytest.raises(ConfigError) as info:
        check_train_options(config("trainer.limit_val_batches=0"))
    message = str(info.value)
    assert "trainer.limit_val_batches=0 runs no validation" in message
    assert "callbacks.early_stopping and callbacks.model_checkpoint monitor val/lmap" in message
    check_train_options(config("trainer.limit_val_batches=0.5"))
    check_train_options(
        config(
            "trainer.limit_val_batches=0",
            "callbacks.early_stopping=null",
            "callbacks.model_checkpoint.monitor=null",
        )
    )


def test_resume_with_fewer_epochs_than_done_is_refused(config) -> None:
    with pytest.raises(ConfigError, match=r"max_epochs=3: the run being resumed has trained 5"):
        check_train_options(config("trainer.max_epochs=3"), epochs_done=5)
    check_train_options(config("trainer.max_epochs=5"), epochs_done=5)  # tests it again
    check_train_options(config("trainer.max_epochs=-1"), epochs_done=5)  # no limit


@pytest.mark.skipif(torch.cuda.is_available(), reason="needs a machine without a CUDA GPU")
def test_a_gpu_requested_without_one_ends_with_status_2(config, tmp_path) -> None:
    with pytest.raises(ConfigError, match=r"trainer.accelerator=gpu: this machine has no CUDA"):
        check_train_options(config("trainer.accelerator=gpu"))
    result = run(
        "train.py",
        [*train_overrides(tmp_path / "data", tmp_path / "run"), "trainer.accelerator=gpu",
         f"hydra.run.dir={tmp_path / 'run'}"],
    )
    assert result.returncode == 2, result.stderr[-2000:]
    assert "error: trainer.accelerator=gpu: this machine has no CUDA GPU" in result.stderr
