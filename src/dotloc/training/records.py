"""The local record of a run: what ``src/runs.py`` lists and reports, with or without W&B.

Every run directory gets:

- ``config.yaml``: the resolved config (written once; a resumed run keeps it),
- ``run.json``: status, start / end time, data, encoder, loss, stem, factor, parameters,
  epochs, best validation metric, checkpoint paths, W&B run link, sweep group,
- ``epochs.jsonl``: one line of metrics per validation epoch,
- ``test_frames.npz`` (``test_held_out_frames.npz``): every test frame's GT and predictions
  (:mod:`dotloc.evaluation.frames_file`), for bootstrap intervals and paired comparisons;
- ``metrics.json``: the final test metrics, in the evaluation's format
  (:mod:`dotloc.evaluation.metrics_file`, AP per threshold included).

``run.json`` also keeps a summary of each test: the metrics the registry marks ``summary``
(:func:`dotloc.evaluation.scores.summary_keys`: L-mAP, L-AP@5..20, F1@5, MAE).

A failed or interrupted attempt to continue a finished run (``resume=``) leaves that run's
record unchanged and notes the attempt under ``last_attempt``.
"""

from __future__ import annotations

import json
import logging
import os
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
from lightning.pytorch.callbacks import Callback, ModelCheckpoint
from lightning.pytorch.loggers import WandbLogger

from dotloc.evaluation.frames import Frame
from dotloc.evaluation.frames_file import frames_file_name, write_frames
from dotloc.evaluation.metrics_file import METRICS_FILE, metrics_document, write_json
from dotloc.evaluation.scores import lookup, summary_keys
from dotloc.run_files import RUN_FILE, read_json_object

EPOCHS_FILE = "epochs.jsonl"
CONFIG_FILE = "config.yaml"
#: What run.json says of how the last attempt ended; a resumed run drops them when it starts.
ATTEMPT_KEYS = ("error", "signal")

log = logging.getLogger(__name__)


def read_record(path: str | os.PathLike) -> dict[str, Any]:
    """The run record at ``path``; {} when there is none. An unreadable one is moved aside to
    ``run.json.corrupt`` (kept, not lost) with a warning naming it."""
    path = Path(path)
    if not path.is_file():
        return {}
    record, problem = read_json_object(path)  # the one reader of run records (dotloc.run_files)
    if problem is None:
        return record
    aside = path.with_name(path.name + ".corrupt")
    os.replace(path, aside)
    log.warning("%s %s; moved it to %s and started a new record.", path, problem, aside)
    return {}


def record_summary(values: dict[str, Any]) -> dict[str, Any]:
    """The summary of a test kept in ``run.json`` (under the test's name): each of
    :func:`~dotloc.evaluation.scores.summary_keys` found in ``values`` (a computed metric's
    values), as its ``kind``."""
    return {k: lookup(k).kind(values[k]) for k in summary_keys() if k in values}




def keep_epochs_before(path: str | os.PathLike, epoch: int) -> int:
    """Drop the lines of ``epochs.jsonl`` for ``epoch`` and later; returns how many were dropped.

    A run that died after logging an epoch but before its checkpoint was written resumes from
    the checkpoint before and trains that epoch again: its first line would be there twice.
    The file is rewritten through a temporary file; lines that are not JSON are kept.
    """
    path = Path(path)
    if not path.is_file():
        return 0
    kept, dropped = [], 0
    for text in path.read_text().splitlines():
        try:
            later = int(json.loads(text).get("epoch", -1)) >= epoch
        except (ValueError, TypeError, AttributeError):
            later = False
        if later:
            dropped += 1
        else:
            kept.append(text)
    if dropped:
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_text("".join(t + "\n" for t in kept))
        os.replace(tmp, path)
    return dropped


def with_sequence_names(frames: list[Frame], datamodule: Any) -> list[Frame]:
    """``frames`` keyed by sequence name, as src/eval.py keys them, instead of the loader's
    integer sequence ids (so a run's frames file pairs with an evaluation's)."""
    dataset = getattr(datamodule, "datasets", {}).get("test") if datamodule is not None else None
    source = getattr(dataset, "source", dataset)  # DotDataset wraps the reader's FrameDataset
    records = getattr(source, "records", None)
    if not records:
        return list(frames)
    names = {int(r.sequence_id): str(r.sequence) for r in records}
    return [
        replace(f, sequence=names[int(f.sequence)])
        if isinstance(f.sequence, (int, np.integer)) and int(f.sequence) in names
        else f
        for f in frames
    ]

class RunRecord(Callback):
    """Keeps ``run.json``, ``epochs.jsonl`` and ``metrics.json`` of the run up to date."""

    def __init__(self, run_dir: str | os.PathLike, summary: dict[str, Any], monitor: str, mode: str = "max") -> None:
        self.run_dir = Path(run_dir)
        self.summary = dict(summary)
        self.monitor = monitor
        self.mode = mode
        self.record: dict[str, Any] = {}
        self._before: dict[str, Any] | None = None  # the record on disk before this attempt

    def _write(self, trainer: L.Trainer) -> None:
        if trainer.is_global_zero:
            write_json(self.run_dir / RUN_FILE, self.record)

    def _checkpoints(self, trainer: L.Trainer) -> dict[str, Any]:
        ckpt = next((c for c in trainer.callbacks if isinstance(c, ModelCheckpoint)), None)
        if ckpt is None:
            return {}
        best = ckpt.best_model_score
        return {
            "best_ckpt": ckpt.best_model_path or None,
            "last_ckpt": ckpt.last_model_path or None,
            "best_score": None if best is None else float(best),
        }

    def on_fit_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        previous = read_record(self.run_dir / RUN_FILE) if trainer.is_global_zero else {}
        self._before = previous
        self._epochs_trimmed = False
        # a resumed run starts clean: the error of the attempt it continues no longer holds
        previous = {k: v for k, v in previous.items() if k not in ATTEMPT_KEYS}
        self.record = {
            **previous,
            **self.summary,
            "status": "running",
            "started": previous.get("started", time.strftime("%Y-%m-%dT%H:%M:%S")),
            "run_dir": str(self.run_dir),
            "monitor": self.monitor,
            "params": sum(p.numel() for p in pl_module.parameters()),
            "resumed": bool(previous),
        }
        url = _wandb_url(trainer)
        if url:
            self.record["wandb_url"] = url
        self._write(trainer)

    def on_validation_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        # after the module's on_validation_epoch_end, so this epoch's metrics are logged
        if trainer.sanity_checking or not trainer.is_global_zero:
            return
        metrics = {k: float(v) for k, v in trainer.callback_metrics.items() if v.numel() == 1}
        line = {"epoch": trainer.current_epoch, "step": trainer.global_step, **metrics}
        if not self._epochs_trimmed:  # a resumed run trains these epochs again
            keep_epochs_before(self.run_dir / EPOCHS_FILE, trainer.current_epoch)
            self._epochs_trimmed = True
        with open(self.run_dir / EPOCHS_FILE, "a") as handle:
            handle.write(json.dumps(line) + "\n")
        value = metrics.get(self.monitor)
        if value is not None:
            best = self.record.get("best_val")
            if best is None or (value > best if self.mode == "max" else value < best):
                self.record["best_val"] = value
                self.record["best_epoch"] = trainer.current_epoch
        self.record["epochs"] = trainer.current_epoch + 1
        self.record.update(self._checkpoints(trainer))
        self._write(trainer)

    def on_fit_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self.record.update(self._checkpoints(trainer))
        self.record["status"] = "trained"
        self.record["epochs"] = trainer.current_epoch
        self._write(trainer)

    def on_test_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        values = getattr(pl_module, "test_results", None)
        if not values or not trainer.is_global_zero:
            return
        doc = metrics_document(values, pl_module.hparams.evaluation.get("mode", "toolkit"))
        stage = getattr(pl_module, "test_stage", "test")
        if stage == "test":
            write_json(self.run_dir / METRICS_FILE, doc)
        else:  # a second test (held-out styles): beside the first one's keys, under its name
            first = read_record(self.run_dir / METRICS_FILE)
            write_json(self.run_dir / METRICS_FILE, {**first, stage: doc})
        frames = getattr(pl_module, "test_frames", None)
        if frames is not None:  # GT and predictions, so intervals and paired tests need no rerun
            frames = with_sequence_names(frames, getattr(trainer, "datamodule", None))
            write_frames(self.run_dir / frames_file_name(stage), frames)
        self.record[stage] = record_summary(values)
        self.record["status"] = "finished"
        self.record["finished"] = time.strftime("%Y-%m-%dT%H:%M:%S")
        self._write(trainer)

    def on_exception(self, trainer: L.Trainer, pl_module: L.LightningModule, exception: BaseException) -> None:
        if not trainer.is_global_zero:
            return
        status = "interrupted" if isinstance(exception, KeyboardInterrupt) else "failed"
        error = f"{type(exception).__name__}: {exception}"
        signal_name = getattr(exception, "signal_name", None)  # dotloc.training.signals
        on_disk = self._before if self._before is not None else read_record(self.run_dir / RUN_FILE)
        if on_disk.get("status") == "finished":
            # a failed attempt to continue a finished run: keep that run's record, note the attempt
            attempt = {"status": status, "error": error, "at": time.strftime("%Y-%m-%dT%H:%M:%S")}
            if signal_name:
                attempt["signal"] = signal_name
            for key in ("epochs", "best_val", "best_epoch"):
                if key in self.record:
                    attempt[key] = self.record[key]
            attempt.update(self._checkpoints(trainer))
            self.record = {**on_disk, "last_attempt": attempt}
        else:
            self.record = {**on_disk, **self.summary, **self.record, "status": status, "error": error}
            if signal_name:
                self.record["signal"] = signal_name
            self.record.setdefault("run_dir", str(self.run_dir))
            self.record.update(self._checkpoints(trainer))
        try:
            self._write(trainer)
        except OSError as err:  # e.g. the disk is full: keep the original error in front
            log.warning("Could not record the %s run in %s: %s", status, self.run_dir / RUN_FILE, err)


def _wandb_url(trainer: L.Trainer) -> str | None:
    for logger in trainer.loggers:
        if isinstance(logger, WandbLogger):
            try:
                run = logger.experiment
                if getattr(run, "settings", None) is not None and run.settings.mode == "offline":
                    return None
                return getattr(run, "url", None)
            except Exception:  # noqa: BLE001 - a logging problem must not stop training
                return None
    return None
