"""The programs: pyproject's console scripts, the src/ shims and the Hydra mains they share."""

from __future__ import annotations

import importlib
import shutil
import subprocess
import sys

import pytest
import tomllib

from dotloc import cli

from .conftest import ROOT

SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


def test_every_console_script_names_a_main_of_the_entry_points_package() -> None:
    assert {"dotloc-train", "dotloc-eval", "dotloc-predict", "dotloc-export", "dotloc-runs"} <= set(SCRIPTS)
    for name, target in SCRIPTS.items():
        module, function = target.split(":")
        assert module == "dotloc.entry_points." + name.removeprefix("dotloc-").replace("-", "_")
        assert callable(getattr(importlib.import_module(module), function))


@pytest.mark.parametrize("name", ["convert", "eval", "eval_tracks", "export", "predict", "track", "runs", "make_synthetic"])
def test_each_src_script_is_a_shim_of_its_entry_point(name: str) -> None:
    code = (ROOT / "src" / f"{name}.py").read_text()
    assert f"from dotloc.entry_points.{name} import " in code
    assert len(code.split('"""')[-1].strip().splitlines()) <= 4  # import, blank, if, call


def _hydra_job(command: list[str]) -> str:
    done = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.skipif(shutil.which("dotloc-eval") is None, reason="dotloc is not pip-installed here")
def test_the_installed_dotloc_eval_composes_conf_eval_from_anywhere(tmp_path) -> None:
    done = subprocess.run(
        ["dotloc-eval", "--cfg", "job", "threshold=0.3"],
        capture_output=True, text=True, timeout=120, check=False, cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "task_name: eval" in done.stdout and "threshold: 0.3" in done.stdout
    helped = subprocess.run(["dotloc-eval", "--help"], capture_output=True, text=True, timeout=120, check=False)
    assert helped.returncode == 0 and "eval is powered by Hydra" in helped.stdout


def test_the_script_and_the_package_main_name_the_hydra_job_alike() -> None:
    script = _hydra_job([sys.executable, "src/predict.py", "--cfg", "hydra", "input=x"])
    module = _hydra_job([sys.executable, "-c", "from dotloc.entry_points.predict import main; main()",
                         "--cfg", "hydra", "input=x"])  # fmt: skip
    for out in (script, module):
        assert "name: predict" in out and "config_name: predict" in out
        assert f"path: {ROOT / 'conf'}" in out


def test_a_bad_override_is_refused_through_the_shim_with_status_2(tmp_path) -> None:
    done = subprocess.run(
        [sys.executable, str(ROOT / "src" / "predict.py"), "input=x", "threshold=abc",
         f"hydra.run.dir={tmp_path}"],
        capture_output=True, text=True, timeout=120, check=False, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1].startswith("error: threshold=abc")


def test_missing_configs_end_with_a_message_not_a_traceback(monkeypatch, tmp_path, capsys) -> None:
    monkeypatch.setattr(cli, "CONF_DIR", tmp_path / "conf")
    with pytest.raises(SystemExit) as ended:
        cli.config_dir()
    assert ended.value.code == 2
    err = capsys.readouterr().err
    assert f"not at {tmp_path / 'conf'}" in err and "pip install -e ." in err


def test_src_train_resolves_its_run_directory_and_refuses_a_bad_override(tmp_path) -> None:
    """src/train.py calls hydra.main itself: importing dotloc.cli registers ${dotloc.first:...}."""
    done = subprocess.run(
        [sys.executable, str(ROOT / "src" / "train.py"), "trainer.max_epochs=abc",
         f"paths.log_dir={tmp_path}"],
        capture_output=True, text=True, timeout=120, check=False, cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith("error: trainer.max_epochs=abc")
