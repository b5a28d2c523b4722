"""Runs in a web UI: MLflow and TensorBoard through Lightning's own loggers, named and tagged
like the W&B run, and the images (sample overlays, the L-AP plot) every logger gets.

- ``logger=mlflow``: :func:`make_mlflow_logger`. Without a tracking URI the store is local:
  an SQLite database ``<store_dir>/mlflow.db`` (``logs/mlflow`` by default) with the
  artifacts beside it, browsed with
  ``mlflow ui --backend-store-uri sqlite:///logs/mlflow/mlflow.db``. ``tracking_uri`` points at
  a server (``http://host:5000``) instead.
- ``logger=tensorboard``: :func:`make_tensorboard_logger`, event files under the run
  directory (``tensorboard --logdir logs``).
- ``logger=many`` combines them with the others (conf/logger/many.yaml).

Each gets the run from training (:func:`run_identity`): its name (the run directory's, with
the sweep in front in a multirun) and the tags of :data:`TAG_KEYS` (encoder, loss, pd, data,
seed, sweep). Hyper-parameters (the resolved config) and per-epoch metrics come through
Lightning as for every logger.
"""

from __future__ import annotations

import importlib.util
import logging
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from lightning.pytorch.loggers import MLFlowLogger, TensorBoardLogger, WandbLogger

from dotloc.errors import ConfigError

log = logging.getLogger(__name__)

#: The run's tags, from its summary (:func:`dotloc.training.train_task.run_summary`).
TAG_KEYS = ("encoder", "loss", "pd", "data", "seed", "sweep")
#: The logger factories that take the run (``run=``) from training.
FACTORIES = (
    "dotloc.training.loggers.make_mlflow_logger",
    "dotloc.training.loggers.make_tensorboard_logger",
    "dotloc.training.wandb_logger.make_wandb_logger",
)
#: The metrics that the TensorBoard HPARAMS tab shows beside each run's hyper-parameters.
HPARAM_METRICS = ("val/lmap", "test/lmap", "test_held_out/lmap")


def _require(package: str, option: str) -> None:
    if importlib.util.find_spec(package) is None:
        raise ConfigError(
            f"{option} needs the {package} package, which is not installed; install it with "
            f"pip install -e \".[ui]\" (or pip install {package}), or choose another logger."
        )


def _text(value: Any) -> str:
    return str(value).lower() if isinstance(value, bool) else str(value)


def run_tags(run: Mapping[str, Any] | None) -> dict[str, str]:
    """The run's tags as text (``{"encoder": "resnet18", "pd": "true", ...}``), for
    :data:`TAG_KEYS` that the run has."""
    run = run or {}
    return {k: _text(run[k]) for k in TAG_KEYS if run.get(k) is not None}


def run_identity(logger_cfg: Mapping[str, Any], summary: Mapping[str, Any], run_name: str) -> dict[str, Any]:
    """What training passes to a logger's factory: ``{"run": {...summary, "name": ...}}`` for
    dotloc's own factories (:data:`FACTORIES`), which name and tag the run from it; ``{}``
    for any other logger (Lightning's CSV logger)."""
    if str(logger_cfg.get("_target_", "")) not in FACTORIES:
        return {}
    return {"run": {**summary, "name": run_name}}


def run_title(run: Mapping[str, Any] | None) -> str | None:
    """The run's name in a UI: the run directory's, ``<sweep>/<job>`` in a multirun."""
    if not run or not run.get("name"):
        return None
    return f"{run['sweep']}/{run['name']}" if run.get("sweep") else str(run["name"])


class DotlocMLFlowLogger(MLFlowLogger):
    """Lightning's MLFlowLogger with the metric names MLflow accepts: ``@`` (``val/f1@5``)
    becomes ``_at_`` (``val/f1_at_5``) instead of being dropped with a warning per epoch.

    A parameter is logged once: training logs the whole resolved config first, and what
    Lightning logs after it at each fit and test (the module's and the data module's own
    hyper-parameters, e.g. the held-out test's ``test_styles``) adds only the keys not logged
    yet, where MLflow would refuse a changed value."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._logged_params: set[str] = set()

    def log_hyperparams(self, params: Any) -> None:
        """Log the keys of ``params`` (nested keys joined by ``/``) that were not logged yet."""
        from lightning.fabric.utilities.logger import _convert_params, _flatten_dict

        flat = _flatten_dict(_convert_params(params))
        new = {k: v for k, v in flat.items() if k not in self._logged_params}
        if new:
            super().log_hyperparams(new)
            self._logged_params.update(new)

    def log_metrics(self, metrics: Mapping[str, float], step: int | None = None) -> None:
        """Log ``metrics`` at ``step`` under MLflow-safe names."""
        super().log_metrics({k.replace("@", "_at_"): v for k, v in metrics.items()}, step)


def make_mlflow_logger(
    store_dir: str | os.PathLike = "logs/mlflow",
    tracking_uri: str | None = None,
    experiment_name: str = "dotloc",
    run_name: str | None = None,
    tags: Sequence[str] = (),
    run: Mapping[str, Any] | None = None,
    **kwargs: Any,
) -> MLFlowLogger:
    """An MLFlowLogger of the run: a local SQLite store in ``store_dir`` (artifacts in
    ``store_dir/artifacts``) unless ``tracking_uri`` names another; the run named
    :func:`run_title` (or ``run_name``) and tagged :func:`run_tags`, plus ``tags`` (the
    config's free tags) as one ``tags`` tag."""
    for name in ("alembic", "mlflow.store.db.utils"):  # the store's table set-up, said once
        logging.getLogger(name).setLevel(logging.WARNING)
    _require("mlflow", "logger=mlflow")
    from mlflow.exceptions import MlflowException  # mlflow: only with logger=mlflow
    from mlflow.tracking import MlflowClient

    artifact_location = kwargs.pop("artifact_location", None)
    if not tracking_uri:
        store = Path(store_dir).expanduser().resolve()
        store.mkdir(parents=True, exist_ok=True)
        tracking_uri = f"sqlite:///{store / 'mlflow.db'}"
        artifact_location = artifact_location or (store / "artifacts").as_uri()
    client = MlflowClient(tracking_uri=tracking_uri)
    if client.get_experiment_by_name(experiment_name) is None:  # made here, not with a warning
        try:
            client.create_experiment(experiment_name, artifact_location=artifact_location)
        except MlflowException:  # a parallel job of the sweep made it first
            if client.get_experiment_by_name(experiment_name) is None:
                raise
    all_tags = run_tags(run)
    free = [str(t) for t in tags or () if t]
    if free:
        all_tags["tags"] = ", ".join(free)
    return DotlocMLFlowLogger(
        experiment_name=experiment_name,
        run_name=run_name or run_title(run),
        tracking_uri=tracking_uri,
        tags=all_tags,
        artifact_location=artifact_location,
        **kwargs,
    )


class DotlocTensorBoardLogger(TensorBoardLogger):
    """Lightning's TensorBoardLogger whose HPARAMS tab links each run's hyper-parameters to
    its L-mAPs (:data:`HPARAM_METRICS`) instead of a placeholder ``hp_metric``, and which writes
    the run's tags as a text summary ``tags``."""

    def __init__(self, *args: Any, run: Mapping[str, Any] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, default_hp_metric=False, **kwargs)
        self.tags = run_tags(run)
        self._hparams_written = False

    def log_hyperparams(self, params: Any, metrics: Any = None) -> None:
        """Save ``params`` (hparams.yaml); the first time (training's whole resolved config),
        also write them as TensorBoard hparams beside the tags."""
        super().log_hyperparams(params, metrics)
        if metrics is not None or self._hparams_written:  # Lightning wrote them, or written
            return
        self._hparams_written = True
        from lightning.fabric.utilities.logger import _convert_params, _flatten_dict
        from torch.utils.tensorboard.summary import hparams  # tensorboard: only when logging

        flat = self._sanitize_params(_flatten_dict(_convert_params(dict(self.hparams))))
        flat.update({f"tag/{k}": v for k, v in self.tags.items()})
        writer = self.experiment._get_file_writer()
        for summary in hparams(flat, dict.fromkeys(HPARAM_METRICS, 0.0)):
            writer.add_summary(summary)
        if self.tags:
            self.experiment.add_text("tags", "  \n".join(f"{k}: {v}" for k, v in self.tags.items()), 0)


def make_tensorboard_logger(
    save_dir: str | os.PathLike, name: str = "tensorboard", version: str | int | None = "",
    run: Mapping[str, Any] | None = None, **kwargs: Any,
) -> TensorBoardLogger:
    """A TensorBoardLogger writing into ``save_dir/name`` (the run directory's ``tensorboard/``
    by default), with the run's tags (:class:`DotlocTensorBoardLogger`)."""
    _require("tensorboard", "logger=tensorboard")
    return DotlocTensorBoardLogger(save_dir=str(save_dir), name=name, version=version, run=run, **kwargs)


def _grid(images: Sequence[np.ndarray]) -> list[np.ndarray]:
    same = len({i.shape for i in images}) == 1
    return [np.concatenate(list(images), axis=1)] if same and len(images) > 1 else list(images)


def log_images(trainer: Any, key: str, images: Sequence[np.ndarray], step: int | None = None) -> None:
    """Log RGB uint8 images (H x W x 3) to every logger of ``trainer`` that takes images: W&B
    one by one, TensorBoard and MLflow side by side in one image per step."""
    if not images:
        return
    for logger in trainer.loggers:
        if isinstance(logger, WandbLogger):
            logger.log_image(key=key, images=list(images), step=step)
        elif isinstance(logger, TensorBoardLogger):
            for i, image in enumerate(_grid(images)):
                tag = key if i == 0 else f"{key}/{i}"
                logger.experiment.add_image(tag, image, global_step=step or 0, dataformats="HWC")
        elif isinstance(logger, MLFlowLogger):
            for i, image in enumerate(_grid(images)):
                name = key if i == 0 else f"{key}_{i}"
                logger.experiment.log_image(logger.run_id, image, key=name, step=step or 0)


def log_image_file(trainer: Any, key: str, path: str | os.PathLike) -> None:
    """Log a PNG file (the L-AP plot) to every logger that takes images; MLflow also keeps
    the file itself as an artifact of the run."""
    import cv2  # speed: OpenCV loads only when an image is logged

    loggers = [lg for lg in trainer.loggers if isinstance(lg, (WandbLogger, TensorBoardLogger, MLFlowLogger))]
    if not loggers:
        return
    for logger in loggers:
        if isinstance(logger, WandbLogger):
            logger.log_image(key=key, images=[str(path)])
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        log.warning("Could not read %s to log it as %s.", path, key)
        return
    rgb = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    for logger in loggers:
        if isinstance(logger, TensorBoardLogger):
            logger.experiment.add_image(key, rgb, global_step=trainer.global_step, dataformats="HWC")
        elif isinstance(logger, MLFlowLogger):
            logger.experiment.log_artifact(logger.run_id, str(path))
            logger.experiment.log_image(logger.run_id, rgb, key=key, step=trainer.global_step)
