"""The types and ranges of the scripts' options, checked in one place.

Hydra passes ``trainer.max_epochs=abc`` or ``data.batch_size=0`` through untouched; the value
would only fail deep inside Lightning or a DataLoader, with a traceback. :data:`SCHEMA` lists,
per script (its Hydra config name), what every typed option accepts, and
:func:`check_options` refuses anything else with a :class:`~dotloc.errors.ConfigError` naming
the option, the value and an example. :func:`dotloc.cli.run_task` checks the command line's
overrides of every script with it before the task starts; the training task also checks
its composed (and, for ``resume=``, merged) config.

Options not listed are checked where they are used (choices such as ``loss.name``, sizes,
paths), with their own messages.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from numbers import Integral
from typing import Any

from omegaconf import DictConfig, ListConfig, OmegaConf

from dotloc.errors import ConfigError


@dataclass(frozen=True)
class Spec:
    """What one option accepts: a predicate and its description for the error message."""

    accepts: Callable[[Any], bool]
    text: str
    example: str

    def __or__(self, other: Spec) -> Spec:
        return Spec(
            lambda v: self.accepts(v) or other.accepts(v), f"{self.text} or {other.text}", self.example
        )


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return _is_int(value) or (isinstance(value, float) and math.isfinite(value))


def integer(minimum: int | None = None, example: str = "1") -> Spec:
    """An integer (not a bool), at least ``minimum``."""
    text = "an integer" if minimum is None else f"an integer >= {minimum}"
    return Spec(lambda v: _is_int(v) and (minimum is None or v >= minimum), text, example)


def number(
    minimum: float | None = None,
    maximum: float | None = None,
    above: float | None = None,
    example: str = "0.5",
    below: float | None = None,
) -> Spec:
    """A finite int or float in ``[minimum, maximum]`` (and ``> above``, ``< below`` when set)."""
    low = f"({above:g}" if above is not None else f"[{minimum:g}" if minimum is not None else None
    high = f"{below:g})" if below is not None else f"{maximum:g}]" if maximum is not None else None
    if low and high:
        description = f"a number in {low}, {high}"
    elif low:
        description = f"a number {'>' if above is not None else '>='} {low[1:]}"
    elif high:
        description = f"a number {'<' if below is not None else '<='} {high[:-1]}"
    else:
        description = "a number"

    def accepts(v: Any) -> bool:
        return (
            _is_number(v)
            and (minimum is None or v >= minimum)
            and (maximum is None or v <= maximum)
            and (above is None or v > above)
            and (below is None or v < below)
        )

    return Spec(accepts, description, example)


def boolean(example: str = "true") -> Spec:
    """true or false."""
    return Spec(lambda v: isinstance(v, bool), "true or false", example)


def null() -> Spec:
    """null (None)."""
    return Spec(lambda v: v is None, "null", "null")


def optional(spec: Spec) -> Spec:
    """``spec`` or null."""
    return spec | null()


def text(pattern: str, description: str, example: str) -> Spec:
    """A string matching ``pattern`` (whole string)."""
    regex = re.compile(pattern)
    return Spec(lambda v: isinstance(v, str) and bool(regex.fullmatch(v)), description, example)


def list_of(item: Spec, length: int | None = None, example: str = "[5, 10]") -> Spec:
    """A list of ``item`` values (of ``length`` items when set; at least one otherwise)."""
    count = f"{length} " if length else ""

    def accepts(v: Any) -> bool:
        if not isinstance(v, (list, tuple)):
            return False
        if (length is not None and len(v) != length) or (length is None and not v):
            return False
        return all(item.accepts(x) for x in v)

    plural = item.text.replace("an integer", "integers").replace("a number", "numbers")
    return Spec(accepts, f"a list of {count}{plural}", example)


def mapping_of(item: Spec, example: str) -> Spec:
    """A mapping from names to ``item`` values."""
    plural = item.text.replace("an integer", "integers").replace("a number", "numbers")

    def accepts(v: Any) -> bool:
        return isinstance(v, Mapping) and all(item.accepts(x) for x in v.values())

    return Spec(accepts, f"a mapping of {plural}", example)


# ---- pairs: sizes and tile grids (every command parses them here) ---------------------


def size_pair(value: Any, option: str) -> tuple[int, int] | None:
    """``[width, height]`` in pixels as two ints >= 1; None stays None.

    Raises:
        ConfigError: not two whole numbers, or one below 1, naming ``option``.
    """
    if value is None:
        return None
    try:
        width, height = (int(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigError(
            f"{option}={_show(value)}: give [width, height] in pixels, e.g. {option}=[640,384]."
        ) from None
    if width < 1 or height < 1:
        raise ConfigError(f"{option}={_show(value)}: width and height must be >= 1 pixel.")
    return width, height


def tile_counts(value: Any, option: str = "tiles") -> tuple[int, int]:
    """A sliding-window grid as (columns, rows): one int n means n x n.

    Raises:
        ConfigError: not an int or a pair of ints, or a count below 1, naming ``option``.
    """
    whole = lambda v: isinstance(v, Integral) and not isinstance(v, bool)
    if whole(value):
        counts = (int(value), int(value))
    else:
        items = list(value) if isinstance(value, Iterable) and not isinstance(value, str) else []
        if len(items) != 2 or not all(whole(v) for v in items):
            raise ConfigError(
                f"{option}={_show(value)}: give [columns, rows] or one int n for n x n, "
                f"e.g. {option}=[4,4]."
            )
        counts = (int(items[0]), int(items[1]))
    if min(counts) < 1:
        raise ConfigError(f"{option}={_show(value)}: the tiles must be >= 1 in each direction.")
    return counts


# ---- the options ------------------------------------------------------------------------

#: A peak threshold: a score strictly between 0 and 1.
_SCORE = number(above=0, below=1, example="0.2")

_BATCHES = Spec(
    (integer(0) | number(0, 1)).accepts,
    "an integer >= 0 (batches) or a number in [0, 1] (a fraction)",
    "10",
)

TRAINER: dict[str, Spec] = {
    "trainer.max_epochs": optional(integer(-1, "100")),
    "trainer.min_epochs": optional(integer(0, "1")),
    "trainer.max_steps": integer(-1, "1000"),
    "trainer.min_steps": optional(integer(0, "100")),
    "trainer.limit_train_batches": optional(_BATCHES),
    "trainer.limit_val_batches": optional(_BATCHES),
    "trainer.limit_test_batches": optional(_BATCHES),
    "trainer.limit_predict_batches": optional(_BATCHES),
    "trainer.overfit_batches": _BATCHES,
    "trainer.val_check_interval": optional(integer(1, "100") | number(above=0, maximum=1)),
    "trainer.check_val_every_n_epoch": optional(integer(1, "1")),
    "trainer.num_sanity_val_steps": integer(-1, "1"),
    "trainer.reload_dataloaders_every_n_epochs": integer(0, "0"),
    "trainer.accumulate_grad_batches": integer(1, "4"),
    "trainer.gradient_clip_val": optional(number(0, example="1.0")),
    "trainer.log_every_n_steps": integer(1, "10"),
    "trainer.fast_dev_run": boolean() | integer(0, "true"),
    "trainer.num_nodes": integer(1, "1"),
    "trainer.devices": integer(-1, "1")
    | list_of(integer(0), example="[0, 1]")
    | text(r"auto|-1|\d+|(\d+,)+\d*", "auto or a GPU list such as '0,1'", "1"),
    "trainer.sync_batchnorm": boolean(),
    "trainer.inference_mode": boolean(),
    "trainer.detect_anomaly": boolean(),
    "trainer.barebones": boolean(),
    "trainer.use_distributed_sampler": boolean(),
    "trainer.enable_checkpointing": optional(boolean()),
    "trainer.enable_progress_bar": optional(boolean()),
    "trainer.enable_model_summary": optional(boolean()),
}

DATA: dict[str, Spec] = {
    "data.batch_size": integer(1, "8"),
    "data.eval_batch_size": optional(integer(1, "4")),
    "data.num_workers": integer(0, "4") | text("auto", "auto", "auto"),
    "data.pin_memory": optional(boolean()),
    "data.prefetch_factor": integer(1, "2"),
    "data.train_every_nth": integer(1, "4"),
    "data.max_samples": optional(
        integer(1, "100") | mapping_of(integer(1), "{train: 100, val: 20}")
    ),
    "data.normalize_on_device": boolean(),
    "data.drop_last": boolean(),
}

TRAIN: dict[str, Spec] = {
    **TRAINER,
    **DATA,
    "seed": integer(example="42"),
    "test": boolean(),
    "skip_finished": boolean(),
    "optimizer.lr": number(above=0, example="3e-4"),
    "optimizer.weight_decay": number(0, example="0.01"),
    "scheduler.eta_min": number(0, example="0.0"),
    "monitor.patience": integer(0, "20"),
    "extraction.threshold": _SCORE,
    "extraction.kernel": integer(1, "3"),
    "targets.sigma": number(above=0, example="0.5"),
    "targets.radius": integer(0, "1"),
    "targets.knn": integer(1, "3"),
    "loss.offset_weight": optional(number(0, example="0.1")),
    "model.channels_last": boolean(),
    "model.compile": boolean(),
}

# eval and predict: their point extraction and loaders
INFERENCE: dict[str, Spec] = {
    "threshold": optional(_SCORE),
    "kernel": optional(integer(1, "3")),
    "batch_size": integer(1, "4"),
    "half": optional(boolean()),
    "progress": boolean(),
    "allow_nonfinite": boolean(),
    "overwrite": boolean(),
}

EVAL: dict[str, Spec] = {
    **INFERENCE,
    **DATA,
    "thresholds": optional(list_of(number(above=0), example="[5, 10, 15]")),
    "relative": boolean(),
    "write_predictions": boolean(),
    "mode": text("toolkit|strict", "toolkit or strict", "toolkit"),
    "jpeg_decoder": text("auto|simplejpeg|opencv|nvjpeg", "auto, simplejpeg, opencv or nvjpeg", "nvjpeg"),
    "blob.sigmas": list_of(number(above=0), example="[1.0, 2.0]"),
    "blob.thresholds": list_of(number(), example="[0.01, 0.02]"),
    "blob.max_val_images": optional(integer(1, "20")),
    "bootstrap.n_boot": integer(0, "1000"),
    "bootstrap.level": number(above=0, maximum=1, example="0.95"),
    "bootstrap.seed": integer(example="0"),
}

PREDICT: dict[str, Spec] = {
    **INFERENCE,
    "max_pixels": optional(integer(1, "100000000")),
    "jpeg_decoder": text("auto|simplejpeg|opencv|nvjpeg", "auto, simplejpeg, opencv or nvjpeg", "nvjpeg"),
    "workers": integer(0, "2"),
    "skip_unreadable": boolean(),
    "blob.sigma": number(above=0, example="2.0"),
    "blob.threshold": number(example="0.02"),
    "video.fps": optional(number(above=0, example="30")),
    "video.line_y": optional(number(example="540")),
    "video.write_video": boolean(),
}

TRACK: dict[str, Spec] = {
    **INFERENCE,
    "max_frames": optional(integer(1, "300")),
    "altitude_m": optional(number(above=0, example="60")),
    "focal_px": optional(number(above=0, example="1356.4")),
    "simulate.miss": number(0, 1, example="0.1"),
    "simulate.false_positives": number(0, example="2.0"),
    "simulate.jitter": number(0, example="1.5"),
    "simulate.seed": integer(example="0"),
    "blob.sigma": number(above=0, example="2.0"),
    "video.outputs": boolean(),
    "video.write_video": boolean(),
    "video.line_y": optional(number(example="540")),
    "evaluate": boolean(),
    "evaluation.threshold": number(0, 1, example="0.5"),
}

EVAL_TRACKS: dict[str, Spec] = {
    "overwrite": boolean(),
    "box_size": number(above=0, example="20"),
    "threshold": number(0, 1, example="0.5"),
    "tap.thresholds": list_of(number(above=0, maximum=1), example="[0.1, 0.15, 0.2]"),
    "tap.distance": number(above=0, example="25.0"),
    "tap.n_frames": optional(integer(1, "300")),
}

EXPORT: dict[str, Spec] = {
    "allow_nonfinite": boolean(),
    "overwrite": boolean(),
    "opset": integer(1, "17"),
    "height": optional(integer(1, "384")),
    "width": optional(integer(1, "640")),
    "all_heads": boolean(),
    "dynamic_hw": boolean(),
    "check": boolean(),
    "half": boolean(),
    "threshold": optional(_SCORE),
    "format": text(r"onnx|weights", "onnx or weights", "weights"),
}

#: Hydra config name (the script) -> option -> what it accepts.
SCHEMA: dict[str, dict[str, Spec]] = {
    "train": TRAIN,
    "eval": EVAL,
    "predict": PREDICT,
    "export": EXPORT,
    "track": TRACK,
    "eval_tracks": EVAL_TRACKS,
    "convert": {"overwrite": boolean()},
}


def check_options(values: Mapping[str, Any], task: str, shown: Mapping[str, str] | None = None) -> None:
    """Refuse the first of ``values`` (option -> value) that ``SCHEMA[task]`` does not accept.

    ``shown`` holds the values as typed (``trainer.max_epochs=abc``) for the message. Options
    that are not in the schema, and values that are interpolations (``${...}``), are left to
    the code that uses them.
    """
    specs = SCHEMA.get(task, {})
    for key, value in values.items():
        spec = specs.get(key)
        if spec is None or (isinstance(value, str) and "${" in value):
            continue
        plain = OmegaConf.to_container(value) if isinstance(value, (DictConfig, ListConfig)) else value
        if not spec.accepts(plain):
            typed = (shown or {}).get(key, _show(plain))
            raise ConfigError(
                f"{key}={typed}: expected {spec.text}; for example {key}={spec.example}."
            )


def _show(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return repr(value)
    return str(value)


def check_config(cfg: DictConfig, task: str) -> None:
    """Check the options of a composed config ``cfg`` of script ``task`` (see :data:`SCHEMA`)."""
    values = {}
    for key in SCHEMA.get(task, {}):
        node = OmegaConf.select(cfg, key, default=_ABSENT, throw_on_resolution_failure=False)
        if node is not _ABSENT:
            values[key] = node
    check_options(values, task)


_ABSENT = object()


def parse_overrides(overrides: Iterable[str]) -> tuple[dict[str, Any], dict[str, str]]:
    """Hydra command-line overrides as ``(option -> value, option -> value as typed)``.

    Values are parsed by Hydra's own grammar (``abc`` a string, ``-1`` an int, ``[5,10]`` a
    list, ``null`` None); deletions (``~key``), group choices and sweeps are left out.
    """
    from hydra.core.override_parser.overrides_parser import OverridesParser

    values: dict[str, Any] = {}
    shown: dict[str, str] = {}
    parser = OverridesParser.create()
    for text_override in overrides:
        try:
            override = parser.parse_override(text_override)
        except Exception:  # noqa: BLE001, S112 - Hydra itself reports unparsable overrides
            continue
        if override.is_delete() or override.is_sweep_override():
            continue
        key = override.key_or_group
        values[key] = override.value()
        shown[key] = text_override.split("=", 1)[1]  # as typed
    return values, shown


def check_command_line() -> None:
    """Check the overrides of the running Hydra job against ``SCHEMA[<its config name>]``;
    nothing outside a Hydra job."""
    try:
        from hydra.core.hydra_config import HydraConfig

        hydra_cfg = HydraConfig.get()
    except ValueError:  # not running under Hydra
        return
    values, shown = parse_overrides(hydra_cfg.overrides.task)
    check_options(values, str(hydra_cfg.job.config_name), shown)


# ---- options that must agree with each other, or with the machine ----------------------


def check_train_options(cfg: DictConfig, epochs_done: int | None = None) -> None:
    """Refuse training options that contradict each other or the machine, before training:

    - ``trainer.limit_val_batches=0`` (no validation) while early stopping or the best
      checkpoint monitors a validation metric (``monitor.metric``), which would never exist;
    - ``trainer.accelerator=gpu`` / ``cuda`` on a machine without a CUDA GPU;
    - a resumed run (``epochs_done`` epochs in its checkpoint) whose ``trainer.max_epochs``
      is below that: it could train nothing.

    Raises:
        ConfigError: naming the options and what to set instead.
    """
    trainer = cfg.get("trainer") or {}
    limit = trainer.get("limit_val_batches")
    callbacks = cfg.get("callbacks") or {}
    watching = [
        f"callbacks.{name}"
        for name in ("early_stopping", "model_checkpoint")
        if (callbacks.get(name) or {}).get("monitor")
    ]
    metric = OmegaConf.select(cfg, "monitor.metric", default="val/lmap")
    if _is_number(limit) and limit == 0 and watching:
        raise ConfigError(
            f"trainer.limit_val_batches={limit} runs no validation, but {' and '.join(watching)} "
            f"monitor {metric}, which would then never be logged. Validate on some batches "
            f"(trainer.limit_val_batches=0.25 or =5), or switch them off: "
            f"callbacks.early_stopping=null callbacks.model_checkpoint.monitor=null."
        )
    accelerator = str(trainer.get("accelerator") or "auto").lower()
    if accelerator in ("gpu", "cuda"):
        import torch  # torch is slow to import: only for a GPU request

        if not torch.cuda.is_available():
            raise ConfigError(
                f"trainer.accelerator={accelerator}: this machine has no CUDA GPU that PyTorch "
                f"can use (torch {torch.__version__}, CUDA build: {torch.version.cuda or 'none'}). "
                f"Train on the CPU with trainer.accelerator=cpu, or let Lightning choose with "
                f"trainer.accelerator=auto."
            )
    max_epochs = trainer.get("max_epochs")
    if epochs_done is not None and _is_int(max_epochs) and 0 <= max_epochs < epochs_done:
        raise ConfigError(
            f"trainer.max_epochs={max_epochs}: the run being resumed has trained {epochs_done} "
            f"epochs already, so it would train nothing. Give trainer.max_epochs >= "
            f"{epochs_done + 1} to train on (e.g. trainer.max_epochs={epochs_done + 10})."
        )


def dataclass_from_mapping(cls: type, values: Any, option: str) -> Any:
    """``cls(**values)`` for an options dataclass built from a dict (e.g. a Hydra node); an
    instance of ``cls`` is returned as it is, None gives the defaults, and unknown keys are a
    ConfigError naming ``option`` (``data.stream``) and the known fields."""
    if isinstance(values, cls):
        return values
    values = dict(values or {})
    known = [f.name for f in dataclasses.fields(cls) if not f.name.startswith("_")]
    unknown = sorted(set(values) - set(known))
    if unknown:
        raise ConfigError(f"{option}: unknown option(s) {unknown}; known: {known}")
    return cls(**values)

