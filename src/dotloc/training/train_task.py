"""The training task, ``train(cfg)``: data, model, callbacks, loggers and trainer from a Hydra
config; fit, then test.

Used by ``src/train.py`` (as ``tracking/track_task.py`` by ``src/track.py``); kept in the
package so that tests and notebooks can call it.
"""

from __future__ import annotations

import logging
import os
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import lightning as L
import torch
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from hydra.utils import instantiate
from lightning.pytorch.plugins import TorchCheckpointIO
from omegaconf import DictConfig, OmegaConf, open_dict

from dotloc.checkpoint import atomic_torch_save
from dotloc.checkpoint_path import checkpoint_option
from dotloc.diskspace import naming_disk_full
from dotloc.errors import ConfigError, DataError, RunDirError
from dotloc.evaluation.metrics_file import METRICS_FILE
from dotloc.models.reduction import mask_size_for
from dotloc.option_types import check_config, check_train_options
from dotloc.reporting.seed_groups import group_runs
from dotloc.training.config import model_arguments, resolve_train_config
from dotloc.training.csv_log import keep_csv_history
from dotloc.training.init_weights import load_initial_weights
from dotloc.training.loggers import run_identity
from dotloc.training.module import DotModule
from dotloc.training.nonfinite import NonFiniteGuard
from dotloc.training.records import CONFIG_FILE, RunRecord, read_record
from dotloc.training.run_dir import (
    RelocatedCheckpoints,
    check_new_run_dir,
    check_outputs_inside,
    is_first_process,
    lock_run_dir,
    relocate,
)
from dotloc.training.signals import ending_on_signals

log = logging.getLogger(__name__)


#: Overrides a resumed run refuses: they change the network its checkpoint holds.
ARCHITECTURE_KEYS = ("pd", "encoder.name", "model.")


def load_resume_config(cfg: DictConfig, overrides: list[str] | None = None) -> tuple[DictConfig, Path]:
    """For ``resume=<run dir>``: the run's own saved config and its last checkpoint.

    ``overrides`` (``key=value`` strings, e.g. ``trainer.max_epochs=150`` or ``test=false``)
    are applied on top of the saved config; by default the command line's own overrides other
    than ``resume``. Group choices (``encoder=resnet50``) and changes of the network
    (``pd=false``, ``model.*``, ``encoder.name``) are refused. Every path the saved config holds
    below the directory the run was created in is moved into ``<run dir>``, so resuming a copy
    writes into the copy only; an output folder still outside it is refused.
    """
    run_dir = Path(cfg.resume).expanduser().absolute()
    saved = run_dir / CONFIG_FILE
    last = run_dir / "checkpoints" / "last.ckpt"
    if not saved.is_file():
        raise ConfigError(
            f"resume={run_dir}: no {CONFIG_FILE} there. Pass the directory of a dotloc training run "
            f"(logs/train/runs/<date>_<time>), the one holding checkpoints/last.ckpt."
        )
    if not last.is_file():
        raise ConfigError(f"resume={run_dir}: {last} does not exist; the run saved no checkpoint yet.")
    resumed = OmegaConf.load(saved)
    if overrides is None:
        overrides = _command_line_overrides()
    extra = [o for o in overrides if not o.split("=", 1)[0].lstrip("+~").startswith(("resume", "hydra."))]
    keys = [o.split("=", 1)[0].lstrip("+~") for o in extra]
    groups = _config_groups()
    chosen = [o for o, k in zip(extra, keys) if "." not in k and (k in groups or isinstance(resumed.get(k), DictConfig))]
    if chosen:
        raise ConfigError(
            f"resume={run_dir} continues the run with its saved config; only value overrides such "
            f"as trainer.max_epochs=150 or test=false can be added, not the group choices {chosen}."
        )
    network = [o for o, k in zip(extra, keys) if k.startswith(ARCHITECTURE_KEYS)]
    if network:
        raise ConfigError(
            f"resume={run_dir}: {network} would change the network that {last.name} holds; a "
            f"resumed run keeps its architecture. Start a new training for another one."
        )
    created_in = OmegaConf.select(resumed, "paths.output_dir", default=None)
    if created_in and str(created_in) != str(run_dir):
        log.info("Resuming %s, created as %s: its paths are moved into %s", run_dir, created_in, run_dir)
        resumed = relocate(resumed, str(created_in), str(run_dir))
    with open_dict(resumed):
        if extra:
            resumed.merge_with(OmegaConf.from_dotlist([o.lstrip("+") for o in extra]))
        resumed.resume = str(run_dir)
        resumed.paths.output_dir = str(run_dir)
    check_outputs_inside(resumed, run_dir)
    if extra:
        log.info("Resuming %s with overrides %s", run_dir, extra)
    return resumed, last


def _config_groups() -> set[str]:
    """The config groups (model, encoder, loss, data, ...): the running Hydra job's, else conf/'s."""
    try:
        return {name.split("/")[0] for name in HydraConfig.get().runtime.choices}
    except ValueError:  # not running under Hydra
        conf = Path(__file__).resolve().parents[3] / "conf"
        if conf.is_dir():
            return {p.name for p in conf.iterdir() if p.is_dir()}
        return {"paths", "hydra", "data", "model", "encoder", "loss", "trainer", "logger",
                "callbacks", "test_data", "experiment", "ablation"}


def _command_line_overrides() -> list[str]:
    try:
        return list(HydraConfig.get().overrides.task)
    except ValueError:  # not running under Hydra
        return []


def run_summary(cfg: DictConfig) -> dict[str, Any]:
    """What the run browser shows of a run, taken from its config."""
    summary = {
        "task": cfg.task_name,
        "data": cfg.data.get("dataset", "?"),
        "encoder": cfg.encoder.name,
        "loss": cfg.loss.name,
        "pd": cfg.model.stem == "pd",
        "stem": cfg.model.stem,
        "factor": cfg.model.factor,
        "seed": cfg.seed,
        "tags": list(cfg.get("tags") or []),
        "experiment": cfg.get("experiment_name"),
        "decoder_attention": cfg.model.get("decoder_attention"),
    }
    sweep = _sweep_group(cfg)
    if sweep:
        summary["sweep"] = sweep
    return summary


def _sweep_group(cfg: DictConfig) -> str | None:
    try:
        hydra_cfg = HydraConfig.get()
        if hydra_cfg.mode == RunMode.MULTIRUN:
            return Path(hydra_cfg.sweep.dir).name
    except ValueError:  # not running under Hydra
        return None
    return None


def build_loggers(cfg: DictConfig, summary: dict[str, Any]) -> list:
    """Loggers from ``cfg.logger``; dotloc's own (W&B, MLflow, TensorBoard) get the run to
    name and tag it by (:func:`dotloc.training.loggers.run_identity`)."""
    loggers = []
    for lg in (cfg.get("logger") or {}).values():
        if lg is None:
            continue
        logger = instantiate(lg, **run_identity(lg, summary, Path(cfg.paths.output_dir).name))
        if is_first_process():
            keep_csv_history(logger)  # a resumed run appends to its metrics.csv
        loggers.append(logger)
    return loggers


def build_callbacks(cfg: DictConfig, summary: dict[str, Any], has_logger: bool) -> list:
    """Callbacks from ``cfg.callbacks`` plus the run record."""
    callbacks = []
    for name, cb in (cfg.get("callbacks") or {}).items():
        if cb is None:
            continue
        if name == "lr_monitor" and not has_logger:
            continue
        callbacks.append(instantiate(cb))
    callbacks.append(RelocatedCheckpoints())
    callbacks.append(NonFiniteGuard())
    callbacks.append(RunRecord(cfg.paths.output_dir, summary, cfg.monitor.metric, cfg.monitor.mode))
    return callbacks


class AtomicCheckpointIO(TorchCheckpointIO):
    """Lightning's checkpoints written like dotloc's own, by
    :func:`~dotloc.checkpoint.atomic_torch_save`: into a temporary file beside the target,
    synced, then renamed over it, so a crash while saving leaves the previous ``last.ckpt``
    whole. (Lightning's default moves a file from the system's temporary folder: a copy, not
    atomic, when that folder is on another filesystem, as on most clusters.) A full disk is
    named as such (:class:`~dotloc.errors.DiskFullError`: the file, its size, the space left)
    instead of torch's ``unexpected pos`` error."""

    def save_checkpoint(
        self, checkpoint: dict[str, Any], path: str | os.PathLike, storage_options: Any | None = None
    ) -> None:
        if storage_options is not None or "://" in str(path):  # remote storage: Lightning's way
            return super().save_checkpoint(checkpoint, path, storage_options)
        with naming_disk_full(path, tensor_bytes(checkpoint), DISK_FULL_HINT):
            atomic_torch_save(checkpoint, path)


DISK_FULL_HINT = (
    "Free some space (old runs under logs/, their checkpoints/ above all), or train into a folder "
    "on another disk (paths.log_dir=... or hydra.run.dir=...); continue this run later with resume=."
)


def tensor_bytes(obj: Any) -> int:
    """Bytes of the tensors in ``obj`` (nested dicts, lists and tuples): about what
    ``torch.save`` writes."""
    if isinstance(obj, torch.Tensor):
        return obj.numel() * obj.element_size()
    if isinstance(obj, dict):
        return sum(tensor_bytes(v) for v in obj.values())
    if isinstance(obj, (list, tuple)):
        return sum(tensor_bytes(v) for v in obj)
    return 0


def build_module(cfg: DictConfig, datamodule) -> DotModule:
    """The LightningModule for a resolved config and its data."""
    normalization = {"mean": [float(v) for v in datamodule.mean], "std": [float(v) for v in datamodule.std]}
    container = lambda node: OmegaConf.to_container(node, resolve=True)
    return DotModule(
        model=model_arguments(cfg),
        loss=container(cfg.loss),
        optimizer=container(cfg.optimizer),
        scheduler=container(cfg.scheduler),
        extraction=container(cfg.extraction),
        evaluation=container(cfg.evaluation),
        normalization=normalization,
        image_size=list(cfg.data.image_size),
        mask_size=list(cfg.data.mask_size),
        nonfinite=cfg.nonfinite,
        targets=container(cfg.targets),
    )


def train(cfg: DictConfig) -> dict[str, Any]:
    """Fit the model described by ``cfg`` and test its best checkpoint; return the test metrics.

    Everything that can be checked is checked before the run directory is touched: the
    options' types, the config, the run directory (locked; a new run needs an unused one), every
    split the run will read (non-empty), the model and the Trainer. A resumed run writes only
    inside its directory, and a failed attempt leaves a finished run's record unchanged.
    """
    ckpt_path = None
    if cfg.get("resume"):
        cfg, ckpt_path = load_resume_config(cfg)
    check_config(cfg, "train")
    check_train_options(cfg, epochs_in(ckpt_path))
    cfg = resolve_train_config(cfg)
    run_dir = Path(cfg.paths.output_dir)
    if cfg.get("skip_finished") and ckpt_path is None and (done := finished_run(cfg, run_dir)) is not None:
        return done
    first = is_first_process()  # DDP workers share the first process's directory and lock
    with ending_on_signals(run_dir), lock_run_dir(run_dir) if first else nullcontext(run_dir):
        if first and ckpt_path is None:
            check_new_run_dir(run_dir)
        with naming_disk_full(run_dir, hint=DISK_FULL_HINT):
            return _fit_and_test(cfg, run_dir, ckpt_path, first)


def epochs_in(ckpt_path: Path | None) -> int | None:
    """The epochs a Lightning checkpoint has trained (its ``epoch`` + 1), None when unknown."""
    if ckpt_path is None:
        return None
    try:
        epoch = torch.load(ckpt_path, map_location="cpu", weights_only=True, mmap=True).get("epoch")
    except Exception:  # noqa: BLE001 - an unreadable checkpoint is Lightning's to report
        return None
    return int(epoch) + 1 if isinstance(epoch, int) else None


def finished_run(cfg: DictConfig, run_dir: Path) -> dict[str, Any] | None:
    """The test metrics of the finished run of this configuration in ``run_dir``, or None when
    there is none (``skip_finished``); a finished run of another configuration is a RunDirError."""
    record, metrics = run_dir / "run.json", run_dir / METRICS_FILE
    if not record.is_file() or read_record(record).get("status") != "finished" or not metrics.is_file():
        return None
    saved = OmegaConf.to_container(OmegaConf.load(run_dir / CONFIG_FILE), resolve=False)
    current = OmegaConf.to_container(cfg, resolve=True)  # as config.yaml is written
    if len(group_runs([saved, current])) != 1 or saved.get("seed") != current.get("seed"):
        raise RunDirError(
            f"{run_dir} holds a finished run of another configuration (skip_finished=true): the "
            f"sweep's grid changed under the same hydra.sweep.dir; give the new grid a directory "
            f"of its own."
        )
    log.info("%s: finished already (skip_finished=true); not trained again", run_dir)
    return read_record(metrics)


def _fit_and_test(cfg: DictConfig, run_dir: Path, ckpt_path: Path | None, first: bool) -> dict[str, Any]:
    L.seed_everything(cfg.seed, workers=True)
    test = bool(cfg.get("test", True))
    datamodule = instantiate(cfg.data, _convert_="all")
    if int(os.environ.get("LOCAL_RANK", "0")) == 0:
        datamodule.prepare_data()  # synthetic data is generated here, before stats are read
    # a missing, broken or empty split ends here, before any weights load or file is written
    datamodule.setup("fit")
    test_dm = None
    if test:
        test_dm = build_test_datamodule(cfg, datamodule)
        test_dm.setup("test")
    check_splits(datamodule, ("train", "val"))
    extra_tests = []
    if test_dm is not None:
        check_splits(test_dm, ("test",))
        extra_tests = held_out_test(cfg, test_dm)
    module = build_module(cfg, datamodule)
    if cfg.get("init_weights") and ckpt_path is None:  # a resumed run has its own weights
        load_initial_weights(module, checkpoint_option(cfg, "init_weights"))
    summary = run_summary(cfg)
    loggers = build_loggers(cfg, summary)
    callbacks = build_callbacks(cfg, summary, has_logger=bool(loggers))
    plugins = {} if cfg.trainer.get("plugins") else {"plugins": [AtomicCheckpointIO()]}
    trainer: L.Trainer = instantiate(
        cfg.trainer, callbacks=callbacks, logger=loggers or False, **plugins
    )
    if first and not (run_dir / CONFIG_FILE).is_file():
        OmegaConf.save(cfg, run_dir / CONFIG_FILE, resolve=True)
    for lg in loggers:
        lg.log_hyperparams(OmegaConf.to_container(cfg, resolve=True))

    trainer.fit(module, datamodule=datamodule, ckpt_path=ckpt_path, weights_only=True)
    if test_dm is None:
        return {}
    best = trainer.checkpoint_callback.best_model_path if trainer.checkpoint_callback else ""
    if best:
        log.info("Testing the best checkpoint %s", best)
    else:
        log.warning("No best checkpoint was saved (e.g. fast_dev_run); testing the current weights.")
    results = {}
    for stage, dm in [("test", test_dm), *extra_tests]:
        module.test_stage = stage
        if best:
            trainer.test(module, datamodule=dm, ckpt_path=best, weights_only=True)
        else:
            trainer.test(module, datamodule=dm)
        results.update(module.test_results if stage == "test" else {stage: module.test_results})
    return results


def held_out_test(cfg: DictConfig, test_dm) -> list[tuple[str, Any]]:
    """``[("test_held_out", data module)]`` when the test data is the synthetic set tested in its
    training styles and the set has a held-out-style split: a second test on styles training
    never saw, reported beside the first (metrics.json ``test_held_out``); else ``[]``."""
    if cfg.get("test_data") or getattr(test_dm, "dataset", None) != "synthetic":
        return []
    if test_dm.test_styles != "in_style" or not (test_dm.root / "test_held_out.txt").is_file():
        return []
    held = instantiate(cfg.data, _convert_="all", test_styles="held_out")
    held.setup("test")
    check_splits(held, ("test",))
    log.info("Testing on the synthetic set's held-out styles (%s) as well.", held.split_file("test"))
    return [("test_held_out", held)]


def check_splits(datamodule, splits: tuple[str, ...]) -> None:
    """Refuse an empty split before training starts (an empty val split would train an epoch,
    then stop in EarlyStopping; an empty test split would show only after training)."""
    check = getattr(datamodule, "check_splits", None)
    if check is not None:
        check(splits)
        return
    for split in splits:  # a data module of another kind: its datasets' lengths
        dataset = getattr(datamodule, "datasets", {}).get(split)
        if dataset is not None and len(dataset) == 0:
            raise DataError(f"The {split} split has no frames; training needs train, val and test frames.")


def build_test_datamodule(cfg: DictConfig, datamodule):
    """The training data module, or for ``test_data=...`` that dataset's, with the model's
    factor and the training normalisation."""
    if not cfg.get("test_data"):
        return datamodule
    test_cfg = cfg.test_data.copy()
    mask_size = mask_size_for(test_cfg.image_size, int(cfg.model.factor), "test_data.image_size")
    with open_dict(test_cfg):
        test_cfg.mask_size = mask_size
        for key in ("num_workers", "batch_size", "eval_batch_size"):  # the loaders follow data.*
            test_cfg[key] = cfg.data.get(key)
        test_cfg.mean = [float(v) for v in datamodule.mean]
        test_cfg.std = [float(v) for v in datamodule.std]
    test_dm = instantiate(test_cfg, _convert_="all")
    test_dm.prepare_data()
    log.info("Testing on %s (%s), trained on %s.", test_cfg.dataset, test_cfg.root, cfg.data.dataset)
    return test_dm
