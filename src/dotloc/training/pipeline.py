"""``train(cfg)``: data, model, callbacks, loggers and trainer from a Hydra config; fit, then test.

Used by ``src/train.py``; kept in the package so that tests and notebooks can call it.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

import lightning as L
from hydra.utils import instantiate
from lightning.pytorch.plugins import TorchCheckpointIO
from omegaconf import DictConfig, OmegaConf, open_dict

from dotloc.checkpoint import atomic_torch_save
from dotloc.errors import ConfigError
from dotloc.training.config import model_arguments, resolve_train_config
from dotloc.training.module import DotModule
from dotloc.training.records import CONFIG_FILE, RunRecord

log = logging.getLogger(__name__)


def load_resume_config(cfg: DictConfig, overrides: list[str] | None = None) -> tuple[DictConfig, Path]:
    """For ``resume=<run dir>``: the run's own saved config and its last checkpoint.

    ``overrides`` (``key=value`` strings, e.g. ``trainer.max_epochs=150``) are applied on top of
    the saved config; by default the command line's own overrides other than ``resume``.
    """
    run_dir = Path(cfg.resume).expanduser()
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
    groups = [o for o in extra if "." not in o.split("=", 1)[0]]
    if groups:
        raise ConfigError(
            f"resume={run_dir} continues the run with its saved config; only value overrides such "
            f"as trainer.max_epochs=150 can be added, not {groups}."
        )
    with open_dict(resumed):
        if extra:
            resumed.merge_with(OmegaConf.from_dotlist([o.lstrip("+") for o in extra]))
        resumed.resume = str(run_dir)
        resumed.paths.output_dir = str(run_dir)
    if extra:
        log.info("Resuming %s with overrides %s", run_dir, extra)
    return resumed, last


def _command_line_overrides() -> list[str]:
    try:
        from hydra.core.hydra_config import HydraConfig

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
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        hydra_cfg = HydraConfig.get()
        if hydra_cfg.mode == RunMode.MULTIRUN:
            return Path(hydra_cfg.sweep.dir).name
    except ValueError:  # not running under Hydra
        return None
    return None


def build_loggers(cfg: DictConfig, summary: dict[str, Any]) -> list:
    """Loggers from ``cfg.logger``; the W&B one named after the run and grouped by sweep."""
    loggers = []
    for name, lg in (cfg.get("logger") or {}).items():
        if lg is None:
            continue
        if "wandb" in name:
            with open_dict(lg):
                lg.name = lg.get("name") or Path(cfg.paths.output_dir).name
                lg.group = lg.get("group") or summary.get("sweep")
                lg.tags = list(lg.get("tags") or []) + [
                    f"encoder:{summary['encoder']}", f"loss:{summary['loss']}",
                    f"pd:{str(summary['pd']).lower()}", f"data:{summary['data']}",
                ]
        loggers.append(instantiate(lg))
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
    callbacks.append(RunRecord(cfg.paths.output_dir, summary, cfg.monitor.metric, cfg.monitor.mode))
    return callbacks


class AtomicCheckpointIO(TorchCheckpointIO):
    """Lightning's checkpoints written like dotloc's own, by
    :func:`~dotloc.checkpoint.atomic_torch_save`: into a temporary file beside the target,
    synced, then renamed over it, so a crash while saving leaves the previous ``last.ckpt``
    whole. (Lightning's default moves a file from the system's temporary folder: a copy, not
    atomic, when that folder is on another filesystem, as on most clusters.)"""

    def save_checkpoint(
        self, checkpoint: dict[str, Any], path: str | os.PathLike, storage_options: Any | None = None
    ) -> None:
        if storage_options is not None or "://" in str(path):  # remote storage: Lightning's way
            return super().save_checkpoint(checkpoint, path, storage_options)
        atomic_torch_save(checkpoint, path)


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
    """Fit the model described by ``cfg`` and test its best checkpoint; return the test metrics."""
    ckpt_path = None
    if cfg.get("resume"):
        cfg, ckpt_path = load_resume_config(cfg)
    cfg = resolve_train_config(cfg)
    run_dir = Path(cfg.paths.output_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    if not (run_dir / CONFIG_FILE).is_file():
        OmegaConf.save(cfg, run_dir / CONFIG_FILE, resolve=True)
    L.seed_everything(cfg.seed, workers=True)

    datamodule = instantiate(cfg.data, _convert_="all")
    if int(os.environ.get("LOCAL_RANK", "0")) == 0:
        datamodule.prepare_data()  # synthetic data is generated here, before stats are read
    datamodule.setup("fit")  # a missing or broken dataset ends here, before any weights load
    module = build_module(cfg, datamodule)
    summary = run_summary(cfg)
    loggers = build_loggers(cfg, summary)
    callbacks = build_callbacks(cfg, summary, has_logger=bool(loggers))
    plugins = {} if cfg.trainer.get("plugins") else {"plugins": [AtomicCheckpointIO()]}
    trainer: L.Trainer = instantiate(
        cfg.trainer, callbacks=callbacks, logger=loggers or False, **plugins
    )
    for lg in loggers:
        lg.log_hyperparams(OmegaConf.to_container(cfg, resolve=True))

    trainer.fit(module, datamodule=datamodule, ckpt_path=ckpt_path, weights_only=True)
    if not cfg.get("test", True):
        return {}
    test_dm = build_test_datamodule(cfg, datamodule)
    best = trainer.checkpoint_callback.best_model_path if trainer.checkpoint_callback else ""
    if best:
        log.info("Testing the best checkpoint %s", best)
        trainer.test(module, datamodule=test_dm, ckpt_path=best, weights_only=True)
    else:
        log.warning("No best checkpoint was saved (e.g. fast_dev_run); testing the current weights.")
        trainer.test(module, datamodule=test_dm)
    return dict(module.test_results)


def build_test_datamodule(cfg: DictConfig, datamodule):
    """The training data module, or for ``test_data=...`` that dataset's, with the model's
    factor and the training normalisation."""
    if not cfg.get("test_data"):
        return datamodule
    test_cfg = cfg.test_data.copy()
    factor = cfg.model.factor
    width, height = (int(v) for v in test_cfg.image_size)
    if width % factor or height % factor:
        raise ConfigError(
            f"test_data.image_size {width}x{height} is not a multiple of the model's factor {factor}."
        )
    with open_dict(test_cfg):
        test_cfg.mask_size = [width // factor, height // factor]
        for key in ("num_workers", "batch_size", "eval_batch_size"):  # the loaders follow data.*
            test_cfg[key] = cfg.data.get(key)
        test_cfg.mean = [float(v) for v in datamodule.mean]
        test_cfg.std = [float(v) for v in datamodule.std]
    test_dm = instantiate(test_cfg, _convert_="all")
    test_dm.prepare_data()
    log.info("Testing on %s (%s), trained on %s.", test_cfg.dataset, test_cfg.root, cfg.data.dataset)
    return test_dm
