"""``dotloc-export`` / ``src/export.py``'s task: a checkpoint to an ONNX file or to a small
weights-only checkpoint (conf/export.yaml).

:func:`run_export` checks the options, loads the checkpoint and exports it with
:func:`~dotloc.inference.onnx_export.export_onnx` (dynamic batch, checked against PyTorch), or
with ``format=weights`` writes its network weights and hyper-parameters alone
(:func:`~dotloc.checkpoint_format.weights_only`; float16 with ``half=true``), a file that
``src/predict.py``, ``src/eval.py`` and ``src/track.py`` take as ``ckpt=``.
"""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from dotloc.checkpoint import load_model, read_checkpoint
from dotloc.checkpoint_format import atomic_torch_save, weights_only
from dotloc.checkpoint_path import checkpoint_option
from dotloc.diskspace import naming_disk_full
from dotloc.errors import ConfigError
from dotloc.inference.onnx_export import DEFAULT_SIZE, export_onnx, training_size
from dotloc.inference.options import extraction_options
from dotloc.run_ownership import check_writable

log = logging.getLogger("dotloc.export")


def _size(cfg: DictConfig, key: str) -> int | None:
    value = cfg.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(f"{key} must be a positive integer (pixels) or null; got {value!r}.")
    return value


def _flag(cfg: DictConfig, key: str) -> bool:
    value = cfg.get(key)
    if not isinstance(value, bool):
        raise ConfigError(f"{key} must be true or false; got {value!r}.")
    return value


FORMATS = ("onnx", "weights")
#: extraction options format=weights stores with the weights (the model's operating point)
OPERATING_OPTIONS = ("threshold", "isolated_threshold", "support_radius")


def _export_weights(cfg: DictConfig, half: bool) -> Path:
    """``format=weights``: the checkpoint's weights and hyper-parameters alone."""
    ckpt = checkpoint_option(cfg)
    suffix = ".fp16.ckpt" if half else ".weights.ckpt"
    out = Path(str(cfg.out)).expanduser() if cfg.get("out") else ckpt.with_name(ckpt.stem + suffix)
    if out.is_dir():
        raise ConfigError(f"out={out} is a folder; give the file to write, e.g. {out / 'model.ckpt'}.")
    if out.resolve() == ckpt.resolve():
        raise ConfigError(f"out={out} would overwrite the checkpoint; give another file name.")
    if out.exists() and not cfg.get("overwrite", False):  # (a default name, say)
        raise ConfigError(f"{out} exists; give out=<another file>, or add overwrite=true.")
    check_writable(out.parent, "out")
    small = weights_only(read_checkpoint(ckpt), half=half)
    stored = {k: cfg.get(k) for k in OPERATING_OPTIONS if cfg.get(k) is not None}
    if stored:  # the operating point chosen for this model (e.g. on validation flights)
        hparams = small["hyper_parameters"]
        extraction = {**(hparams.get("extraction") or {}), **stored}
        checked = extraction_options({"extraction": extraction})  # refuses a bad pair, named
        extraction.update({k: checked[k] for k in stored if k in checked})
        hparams["extraction"] = extraction
    load_model(ckpt)  # the weights build the configured network and are finite
    with naming_disk_full(out):
        atomic_torch_save(small, out)
    log.info("wrote %s (%.1f MB, %s weights)", out, out.stat().st_size / 2**20,
             "float16" if half else "full-precision")
    return out


def run_export(cfg: DictConfig) -> Path:
    """Check the options and export the checkpoint ``cfg.ckpt``; returns the path written."""
    if OmegaConf.is_missing(cfg, "ckpt") or cfg.get("ckpt") in (None, ""):
        raise ConfigError("ckpt is required: python src/export.py ckpt=path/to/model.ckpt")
    opset = cfg.get("opset")
    if isinstance(opset, bool) or not isinstance(opset, int) or opset < 1:
        raise ConfigError(f"opset must be a positive integer (17 works); got {opset!r}.")
    fmt = cfg.get("format", "onnx")
    if fmt not in FORMATS:
        raise ConfigError(f"format must be one of {list(FORMATS)}; got {fmt!r}.")
    half = _flag(cfg, "half")
    if fmt == "weights":
        return _export_weights(cfg, half)
    if half:
        raise ConfigError("half=true is for format=weights; the ONNX graph is exported in float32.")
    for key in OPERATING_OPTIONS:
        if cfg.get(key) is not None:
            raise ConfigError(
                f"{key}= is stored with format=weights; an ONNX graph outputs the network's maps "
                "(give it to the program that extracts points from them)."
            )
    sizes = {key: _size(cfg, key) for key in ("height", "width")}
    flags = {key: _flag(cfg, key) for key in ("all_heads", "dynamic_hw", "check")}
    ckpt = checkpoint_option(cfg)
    out = Path(str(cfg.out)).expanduser() if cfg.get("out") else ckpt.with_suffix(".onnx")
    if out.is_dir():
        raise ConfigError(f"out={out} is a folder; give the .onnx file to write, e.g. {out / 'model.onnx'}.")
    if out.resolve() == ckpt.resolve():
        raise ConfigError(f"out={out} would overwrite the checkpoint; give a .onnx file name.")
    check_writable(out.parent, "out")  # a file in the way, no permission: before any work
    model, hparams = load_model(ckpt)
    height, width = training_size(hparams) or DEFAULT_SIZE
    with naming_disk_full(out):  # a full disk names the file and the space left
        report = export_onnx(
            model,
            out,
            height=sizes["height"] or height,
            width=sizes["width"] or width,
            opset=opset,
            **flags,
        )
    checked = (
        "" if report.max_abs_diff is None else f", max |onnx - torch| = {report.max_abs_diff:.2e}"
    )
    log.info(
        "wrote %s: input (batch, 3, %d, %d), outputs %s%s",
        report.path,
        report.height,
        report.width,
        ", ".join(report.outputs),
        checked,
    )
    return report.path
