"""What training prints for a person reading its output: one line per epoch when the output is
not a terminal, and a short summary at the end.

With output to a file (``nohup``, a cluster job) the progress bar draws nothing, so
:class:`EpochLines` logs one line per validation instead (epoch, step, training loss, the
monitored metric, time since the start). :func:`training_summary` is the text training ends on:
the run folder, both test scores (in-style ``test`` and ``test_held_out`` L-mAP) and the
commands that evaluate and use this run (``ckpt=<run dir>``).
"""

from __future__ import annotations

import logging
import math
import shlex
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import lightning as L
from hydra.core.hydra_config import HydraConfig
from lightning.pytorch.callbacks import Callback
from lightning.pytorch.utilities import rank_zero_only
from omegaconf import DictConfig

from dotloc.errors import ConfigError

log = logging.getLogger(__name__)

#: Command-line overrides of a training run that the evaluation of its data needs.
DATA_OVERRIDES = ("data=", "data.", "paths.data_dir=", "paths.root_dir=")
#: ``data.*`` options of training only, left out of the evaluation command.
TRAINING_ONLY = ("data.batch_size", "data.num_workers", "data.train_crop", "data.augment")


def _elapsed(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}"


def _number(value: Any, digits: int = 2) -> str:
    try:
        value = float(value)
    except (TypeError, ValueError):
        return "n/a"
    return "n/a" if math.isnan(value) else f"{value:.{digits}f}"


class EpochLines(Callback):
    """Logs ``epoch 3/40 step 96 loss 12.345 val/lmap 23.45 time 0:01:23`` after each
    validation, when ``enabled`` (``"auto"``: when standard output is not a terminal)."""

    def __init__(self, enabled: bool | str = "auto", monitor: str = "val/lmap") -> None:
        if enabled not in (True, False, "auto"):
            raise ConfigError(f"callbacks.epoch_lines.enabled must be true, false or auto; got {enabled!r}.")
        self.enabled = enabled
        self.monitor = monitor
        self._start = time.monotonic()

    @property
    def active(self) -> bool:
        """Whether the lines are printed (``auto``: standard output is no terminal)."""
        if self.enabled == "auto":
            isatty = getattr(sys.stdout, "isatty", None)
            return not (isatty is not None and isatty())
        return bool(self.enabled)

    def on_fit_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._start = time.monotonic()

    def on_validation_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking or not trainer.is_global_zero or not self.active:
            return
        log.info("%s", self.line(trainer))

    def line(self, trainer: L.Trainer) -> str:
        """This validation's line: epoch (of max_epochs), step, training loss, monitored
        metric, time since fit start."""
        metrics = trainer.callback_metrics
        loss = metrics.get("train/loss_epoch", metrics.get("train/loss"))
        total = f"/{trainer.max_epochs}" if trainer.max_epochs and trainer.max_epochs > 0 else ""
        return (
            f"epoch {trainer.current_epoch + 1}{total}  step {trainer.global_step}  "
            f"loss {_number(loss, 4)}  {self.monitor} {_number(metrics.get(self.monitor))}  "
            f"time {_elapsed(time.monotonic() - self._start)}"
        )


def data_overrides(overrides: Sequence[str]) -> list[str]:
    """The overrides of ``overrides`` that say which data a run was tested on (``data=...``,
    ``data.*``, ``paths.data_dir=``), less those of training only (batch size, workers, crop,
    augmentation)."""
    kept = []
    for override in overrides:
        key = override.lstrip("+~")
        if key.startswith(DATA_OVERRIDES) and not key.startswith(TRAINING_ONLY):
            kept.append(key)
    return kept


def training_summary(
    run_dir: str | Path,
    results: Mapping[str, Any],
    dataset: str | None = None,
    overrides: Sequence[str] = (),
) -> str:
    """The text training ends on: the run folder, the L-mAP of each test (in-style ``test``
    and, for the synthetic set, ``test_held_out``) and the eval / predict commands for this
    run. ``overrides`` are the training's command-line overrides (its data ones are kept in
    the eval command, so it evaluates the same data)."""
    run = shlex.quote(str(run_dir))
    lines = [f"Run folder: {run_dir}"]
    held_out = results.get("test_held_out") if isinstance(results.get("test_held_out"), Mapping) else None
    if "lmap" in results:
        name = "test (in-style) " if held_out is not None else "test"
        lines.append(f"  {name:<16} L-mAP {_number(results['lmap'])} %  ({_details(results)})")
    if held_out is not None:
        lines.append(f"  {'test_held_out':<16} L-mAP {_number(held_out.get('lmap'))} %  ({_details(held_out)})")
    if "lmap" not in results:
        lines.append("  not tested (test=false)")
    data = data_overrides(overrides)
    if dataset and not any(o.startswith("data=") for o in data):
        data.insert(0, f"data={dataset}")
    data_args = " ".join(shlex.quote(o) for o in data)
    lines.append("Evaluate it:  python src/eval.py ckpt=" + run + (f" {data_args}" if data_args else ""))
    if held_out is not None:
        lines.append(f"  held out:    python src/eval.py ckpt={run} {data_args} data.test_styles=held_out".rstrip())
    lines.append(f"Use it:       python src/predict.py ckpt={run} input=<image, folder or video>")
    return "\n".join(lines)


def _details(values: Mapping[str, Any]) -> str:
    """L-AP@10 (percent), F1 (a fraction, as in metrics.json) and MAE of one test."""
    f1_key = next((str(k) for k in values if str(k).startswith("f1@")), "f1@5")
    return (
        f"L-AP@10 {_number(values.get('ap@10'))} %, {f1_key.upper()} {_number(values.get(f1_key), 3)} "
        f"(0-1), MAE {_number(values.get('mae'))}"
    )


@rank_zero_only
def print_summary(cfg: DictConfig, results: Mapping[str, Any]) -> None:
    """Print :func:`training_summary` of the run ``cfg`` describes (its ``paths.output_dir``,
    dataset and command-line overrides) on standard output, from the first process only."""
    try:
        overrides = list(HydraConfig.get().overrides.task)
    except ValueError:  # not running under Hydra
        overrides = []
    run_dir = cfg.paths.output_dir  # a resumed run's own directory too
    dataset = cfg.data.get("dataset") if cfg.get("data") is not None else None
    print(training_summary(run_dir, results, dataset, overrides), flush=True)
