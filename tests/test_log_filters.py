"""Each log line is printed once: Hydra's console handler (conf/hydra/default.yaml) leaves
Lightning's lines to Lightning's own console handler and drops records marked console=False;
the run's log file keeps every line."""

from __future__ import annotations

import logging
import logging.config
import subprocess
import sys
import textwrap

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from dotloc.log_filters import ConsoleOnce
from tests.conftest import CONF


def _record(name: str, **extra) -> logging.LogRecord:
    record = logging.LogRecord(name, logging.INFO, __file__, 1, "message", None, None)
    record.__dict__.update(extra)
    return record


def test_the_filter_leaves_out_lightning_and_console_false_records():
    once = ConsoleOnce()
    assert once.filter(_record("dotloc.training.train_task"))
    assert once.filter(_record("lightningish"))  # another package, not a child of lightning
    assert not once.filter(_record("lightning"))
    assert not once.filter(_record("lightning.pytorch.utilities.rank_zero"))
    assert not once.filter(_record("dotloc", console=False))


def test_the_training_log_config_prints_every_line_once(tmp_path):
    """The job logging of conf/train.yaml, applied in a fresh interpreter that then imports
    Lightning (as the programs do, after Hydra set logging up) and logs through both."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", return_hydra_config=True, overrides=[f"hydra.run.dir={tmp_path}"])
    logging_cfg = OmegaConf.to_container(cfg.hydra.job_logging, resolve=False)
    logging_cfg["handlers"]["file"]["filename"] = str(tmp_path / "train.log")
    script = textwrap.dedent(
        f"""
        import logging, logging.config
        logging.config.dictConfig({logging_cfg!r})
        import lightning.pytorch  # adds its own console handler, as in a training
        logging.getLogger("lightning.pytorch.utilities.rank_zero").info("seed set")
        logging.getLogger("dotloc.training.train_task").info("testing the best checkpoint")
        logging.getLogger("dotloc").error("the error line", extra={{"console": False}})
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    console = done.stdout + done.stderr
    assert console.count("seed set") == 1, console
    assert console.count("testing the best checkpoint") == 1, console
    assert "the error line" not in console
    written = (tmp_path / "train.log").read_text()
    for line in ("seed set", "testing the best checkpoint", "the error line"):
        assert written.count(line) == 1, written


def test_an_error_is_printed_once(tmp_path):
    """A bad option ends with one ``error: ...`` line, not a log line beside it."""
    done = subprocess.run(
        [sys.executable, str(CONF.parent / "src" / "export.py"), f"ckpt={tmp_path / 'none.ckpt'}"],
        capture_output=True, text=True, check=False, cwd=tmp_path, timeout=300,
    )
    assert done.returncode == 2
    console = done.stdout + done.stderr
    assert console.count("none.ckpt does not exist") == 1, console
    assert done.stderr.strip().splitlines()[-1].startswith("error: ")
