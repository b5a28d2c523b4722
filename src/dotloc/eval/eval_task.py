"""``src/eval.py``'s task: a ``conf/eval.yaml`` config to one evaluation, its files and summary.

:func:`run_eval` checks the options (before any model or data is read), builds the option
groups (:mod:`dotloc.eval.options`) from the config, runs one of
:mod:`dotloc.eval.evaluate`'s evaluations, writes the run directory
(:func:`~dotloc.eval.outputs.write_outputs`) and prints the summary.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf
from rich.console import Console

from dotloc.checkpoint_path import checkpoint_option
from dotloc.data.images import use_jpeg_decoder
from dotloc.errors import ConfigError
from dotloc.eval.evaluate import evaluate_blob, evaluate_checkpoint, evaluate_predictions
from dotloc.eval.loading import check_image_split
from dotloc.eval.options import BlobTuning, InferenceOptions, ScoringOptions
from dotloc.eval.outputs import summary_rows, summary_table, write_outputs
from dotloc.evaluation.bootstrap import UNITS
from dotloc.evaluation.lap import MODES
from dotloc.evaluation.prediction_files import MISSING_POLICIES
from dotloc.evaluation.results import EvaluationResult
from dotloc.inference.options import EXTRACTION_OPTIONS, refuse_extraction_options

log = logging.getLogger(__name__)

SOURCES = ("ckpt", "preds", "baseline")
DEVICES = ("auto", "cpu", "cuda")


def check_config(cfg: Any) -> str:
    """Which of ckpt, preds and baseline the config evaluates; every option that can be checked
    without reading a model or data is, so that a bad one fails first.

    Raises:
        ConfigError: not exactly one source, or an option value that cannot be used with it.
    """
    given = [k for k in SOURCES if cfg.get(k) not in (None, "")]
    if len(given) != 1:
        found = f"got {', '.join(f'{k}={cfg.get(k)}' for k in given)}" if given else "got none"
        raise ConfigError(
            "Give exactly one of ckpt=PATH (a dotloc checkpoint), preds=DIR (prediction files "
            f"<stem>_loc.txt) or baseline=blob; {found}."
        )
    if given == ["baseline"] and cfg.baseline != "blob":
        raise ConfigError(f"baseline={cfg.baseline!r}: the one baseline is blob.")
    unit = str((cfg.get("bootstrap") or {}).get("unit", "auto"))
    if unit not in UNITS:
        raise ConfigError(f"bootstrap.unit={unit!r}: choose one of {', '.join(UNITS)}.")
    if cfg.mode not in MODES:
        raise ConfigError(f"mode={cfg.mode!r}: choose one of {', '.join(MODES)}.")
    if str(cfg.get("device", "auto")).split(":")[0] not in DEVICES:
        raise ConfigError(f"device={cfg.device!r}: use auto, cpu, cuda or cuda:<index>.")
    if given != ["preds"]:  # before any model is loaded
        check_image_split(cfg.split)
    if given == ["preds"] and cfg.missing not in MISSING_POLICIES:
        raise ConfigError(f"missing={cfg.missing!r}: choose one of {', '.join(MISSING_POLICIES)}.")
    extraction = {k: cfg.get(k) for k in EXTRACTION_OPTIONS}
    if given == ["ckpt"]:
        InferenceOptions.from_config(cfg).extraction()  # a bad value fails before the model loads
    else:
        refuse_extraction_options(
            extraction,
            "preds= (prediction files hold points already)" if given == ["preds"] else
            "baseline=blob",
            "leave it out (baseline=blob is tuned over blob.thresholds on the val split)."
            if given == ["baseline"] else "leave it out.",
        )
    return given[0]


def evaluate_config(cfg: Any) -> tuple[str, EvaluationResult]:
    """The evaluation ``cfg`` describes (after :func:`check_config`): its source and result."""
    which = check_config(cfg)
    use_jpeg_decoder(cfg.get("jpeg_decoder"))
    data = OmegaConf.to_container(cfg.data, resolve=True)
    scoring = ScoringOptions.from_config(cfg)
    progress = bool(cfg.get("progress", True))
    if which == "preds":
        return which, evaluate_predictions(
            cfg.preds, data, cfg.split, missing=cfg.missing, scoring=scoring
        )
    if which == "baseline":
        blob = OmegaConf.to_container(cfg.blob, resolve=True) if cfg.get("blob") else None
        return which, evaluate_blob(
            data,
            cfg.split,
            blob=BlobTuning.from_mapping(blob),
            batch_size=cfg.batch_size,
            scoring=scoring,
            progress=progress,
        )
    return which, evaluate_checkpoint(
        checkpoint_option(cfg),
        data,
        cfg.split,
        device=cfg.device,
        inference=InferenceOptions.from_config(cfg),
        scoring=scoring,
        progress=progress,
    )


def run_eval(cfg: Any, out_dir: str | os.PathLike | None = None) -> EvaluationResult:
    """Run the evaluation a ``conf/eval.yaml`` config describes; write its files into
    ``out_dir`` (default ``cfg.paths.output_dir``) and print its summary."""
    which, result = evaluate_config(cfg)
    boot = cfg.get("bootstrap") or {}
    n_boot = int(boot.get("n_boot", 1000))
    if n_boot < 0:
        raise ConfigError(f"bootstrap.n_boot={n_boot}: give a number of replicates, or 0 for no interval.")
    level, seed = float(boot.get("level", 0.95)), int(boot.get("seed", 0))
    if n_boot > 0:
        result.add_interval(
            n_boot=n_boot, unit=str(boot.get("unit", "auto")), level=level, seed=seed
        )
    result.add_calibration(n_boot=n_boot, level=level, seed=seed)
    out_dir = Path(out_dir if out_dir is not None else cfg.paths.output_dir)
    write_predictions = which != "preds" and bool(cfg.get("write_predictions", True))
    paths = write_outputs(result, out_dir, predictions=write_predictions)
    log.info("Results: %s", "; ".join(f"{name} {value}" for name, value in summary_rows(result)))
    console = Console()
    console.print(summary_table(result))
    for name, path in paths.items():
        console.print(f"{name}: {path}", highlight=False, soft_wrap=True)
    return result
