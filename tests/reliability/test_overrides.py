"""Wrong-typed or out-of-range overrides end as ``error: ...`` with exit status 2, for every
script alike: one schema (dotloc.option_types) checked by dotloc.cli.run_task before the task
starts, and by the training pipeline on its composed (or resumed) config."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import pytest
from hydra import compose, initialize_config_dir

from dotloc.cli import run_task
from dotloc.errors import ConfigError
from dotloc.option_types import SCHEMA, check_config, check_options, parse_overrides
from dotloc.training.train_task import train

from .conftest import CONF, compose_train, run


def _check(task: str, *overrides: str) -> None:
    values, shown = parse_overrides(list(overrides))
    check_options(values, task, shown)


#: The overrides of the issue, per script: each must end as ``error: ...`` with status 2.
ISSUE_CASES = [
    ("train", ["trainer.max_epochs=abc"], "trainer.max_epochs=abc: expected an integer >= -1"),
    ("train", ["data.batch_size=-1"], "data.batch_size=-1: expected an integer >= 1"),
    ("train", ["data.batch_size=0"], "data.batch_size=0: expected an integer >= 1"),
    (
        "eval",
        ["baseline=blob", "thresholds=[abc]"],
        "thresholds=[abc]: expected a list of numbers > 0 or null; for example thresholds=[5",
    ),
    ("eval", ["baseline=blob", "threshold=abc"], "threshold=abc: expected a number in (0, 1) or null"),
    ("predict", ["baseline=blob", "input=a.jpg", "threshold=abc"], "threshold=abc: expected a number"),
    ("predict", ["baseline=blob", "input=a.jpg", "batch_size=0"], "batch_size=0: expected an integer >= 1"),
]

#: Out-of-range values of every program, refused before the task starts.
RANGE_CASES = [
    ("eval_tracks", ["tracks=t", "box_size=-20"], "box_size=-20: expected a number > 0"),
    ("eval_tracks", ["tracks=t", "box_size=0"], "box_size=0: expected a number > 0"),
    ("eval_tracks", ["tracks=t", "tap.thresholds=[2.0]"], "tap.thresholds=[2.0]: expected a list of numbers in (0, 1]"),
    ("eval_tracks", ["tracks=t", "threshold=1.5"], "threshold=1.5: expected a number in [0, 1]"),
    ("track", ["input=v", "max_frames=0"], "max_frames=0: expected an integer >= 1 or null"),
    ("track", ["input=v", "simulate.miss=2"], "simulate.miss=2: expected a number in [0, 1]"),
    ("predict", ["baseline=blob", "input=a.jpg", "threshold=1.5"], "threshold=1.5: expected a number in (0, 1)"),
    ("eval", ["baseline=blob", "bootstrap.level=2"], "bootstrap.level=2: expected a number in (0, 1]"),
    ("eval", ["baseline=blob", "mode=lenient"], "mode=lenient: expected toolkit or strict"),
    ("train", ["extraction.threshold=0"], "extraction.threshold=0: expected a number in (0, 1)"),
    ("export", ["ckpt=m.ckpt", "allow_nonfinite=maybe"], "allow_nonfinite=maybe: expected true or false"),
]


@pytest.mark.parametrize(("task", "args", "message"), RANGE_CASES)
def test_out_of_range_values_of_every_program_end_with_status_2(task, args, message, capsys) -> None:
    started = []
    with hydra_job(task, args), pytest.raises(SystemExit) as info:
        run_task(lambda: started.append(True))
    assert info.value.code == 2 and not started
    assert capsys.readouterr().err.startswith(f"error: {message}")


@contextmanager
def hydra_job(task: str, overrides: list[str]) -> Iterator[None]:
    """Within the block, Hydra's job state is that of ``python src/<task>.py overrides...``."""
    from hydra.core.hydra_config import HydraConfig

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(task, overrides=overrides, return_hydra_config=True)
    HydraConfig.instance().set_config(cfg)
    try:
        yield
    finally:
        HydraConfig.instance().cfg = None


@pytest.mark.parametrize(("task", "args", "message"), ISSUE_CASES)
def test_run_task_ends_a_wrong_override_with_status_2_before_the_task(
    task, args, message, capsys
) -> None:
    started = []
    with hydra_job(task, args), pytest.raises(SystemExit) as info:
        run_task(lambda: started.append(True))
    assert info.value.code == 2 and not started
    assert capsys.readouterr().err.startswith(f"error: {message}")


@pytest.mark.parametrize(
    ("script", "args", "message"),
    [(f"{task}.py", args, message) for task, args, message in ISSUE_CASES[:1]],
)
def test_scripts_end_a_wrong_typed_override_with_status_2(tmp_path, script, args, message) -> None:
    # (src/train.py imports torch only after run_task's check: this run takes a second or two)
    result = run(script, [*args, f"hydra.run.dir={tmp_path / 'run'}"], timeout=300)
    assert result.returncode == 2, result.stderr[-2000:]
    assert f"error: {message}" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    ("task", "override", "message"),
    [
        ("train", "trainer.max_epochs=1.5", r"trainer.max_epochs=1.5: expected an integer"),
        ("train", "trainer.max_epochs=true", r"trainer.max_epochs=true: expected an integer"),
        ("train", "trainer.limit_train_batches=1.5", r"an integer >= 0 \(batches\) or a number in \[0, 1\]"),
        ("train", "trainer.fast_dev_run=-1", r"trainer.fast_dev_run=-1: expected true or false or an integer >= 0"),
        ("train", "trainer.devices=abc", r"trainer.devices=abc: expected an integer >= -1"),
        ("train", "data.num_workers=-2", r"data.num_workers=-2: expected an integer >= 0"),
        ("train", "data.max_samples=0", r"data.max_samples=0: expected an integer >= 1"),
        ("train", "optimizer.lr=fast", r"optimizer.lr=fast: expected a number > 0; for example optimizer.lr=3e-4"),
        ("train", "optimizer.lr=0", r"optimizer.lr=0: expected a number > 0"),
        ("train", "optimizer.lr=nan", r"optimizer.lr=nan: expected a number > 0"),
        ("train", "seed=abc", r"seed=abc: expected an integer"),
        ("train", "test=maybe", r"test=maybe: expected true or false"),
        ("train", "+trainer.max_epochs=abc", r"trainer.max_epochs=abc"),
        ("eval", "batch_size=0", r"batch_size=0: expected an integer >= 1"),
        ("eval", "thresholds=[]", r"thresholds=\[\]: expected a list of numbers > 0"),
        ("eval", "thresholds=[5,-1]", r"thresholds=\[5,-1\]: expected a list of numbers > 0"),
        ("eval", "kernel=3.5", r"kernel=3.5: expected an integer >= 1"),
        ("predict", "workers=-1", r"workers=-1: expected an integer >= 0"),
        ("predict", "blob.sigma=0", r"blob.sigma=0: expected a number > 0"),
        ("export", "height=0", r"height=0: expected an integer >= 1"),
    ],
)
def test_wrong_values_are_refused_naming_option_and_value(task, override, message) -> None:
    with pytest.raises(ConfigError, match=message):
        _check(task, override)


@pytest.mark.parametrize(
    ("task", "overrides"),
    [
        ("train", ["trainer.max_epochs=-1", "trainer.max_epochs=null", "trainer.fast_dev_run=true"]),
        ("train", ["trainer.fast_dev_run=3", "trainer.limit_train_batches=0.25", "trainer.limit_val_batches=2"]),
        ("train", ["trainer.devices=2", "trainer.devices=[0,1]", "trainer.devices='0,1'", "trainer.devices=auto"]),
        ("train", ["data.max_samples={train:2,val:1}", "optimizer.lr=1e-3", "seed=-3", "test=false"]),
        ("train", ["encoder=resnet18", "loss.name=whatever", "~trainer.profiler", "trainer.max_epochs=${seed}"]),
        ("eval", ["thresholds=[5,10.5]", "threshold=null", "threshold=0.3", "kernel=5"]),
        ("predict", ["threshold=0.5", "video.fps=null", "workers=0"]),
    ],
)
def test_good_values_pass(task, overrides) -> None:
    _check(task, *overrides)


def test_the_pipeline_checks_its_composed_config_before_writing(tmp_path) -> None:
    run_dir = tmp_path / "run"
    cfg = compose_train(["data.batch_size=0", "encoder.weights=null"], run_dir)
    with pytest.raises(ConfigError, match=r"data.batch_size=0: expected an integer >= 1"):
        train(cfg)
    assert not run_dir.exists()


@pytest.mark.parametrize("task", ["train", "eval", "predict", "export"])
def test_every_schema_option_exists_and_its_default_passes(task) -> None:
    from omegaconf import OmegaConf

    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(task)
    missing = [k for k in SCHEMA[task] if OmegaConf.select(cfg, k, default="<absent>") == "<absent>"]
    assert missing == [], f"conf/{task}.yaml has no {missing}: fix dotloc.option_types.SCHEMA"
    check_config(cfg, task)
