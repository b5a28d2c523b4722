"""Options shared by the commands that run a model: the device and point-extraction settings."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import torch

from dotloc.errors import ConfigError
from dotloc.neighbour_support import DEFAULT_SUPPORT_RADIUS, check_support
from dotloc.point_extraction import REFINES


def resolve_device(device: str | torch.device = "auto") -> torch.device:
    """``"auto"``: CUDA when available, else CPU; otherwise the named device, checked."""
    if isinstance(device, torch.device):
        return device
    name = str(device).strip().lower()
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        resolved = torch.device(name)
    except RuntimeError:
        raise ConfigError(
            f"device={device!r} is not a device; use auto, cpu, cuda or cuda:N."
        ) from None
    if resolved.type == "cuda" and not torch.cuda.is_available():
        raise ConfigError(f"device={device!r}: CUDA is not available here; use device=auto or cpu.")
    if resolved.type == "mps" and not torch.backends.mps.is_available():
        raise ConfigError(f"device={device!r}: MPS is not available here; use device=auto or cpu.")
    return resolved


def extraction_options(
    hparams: Mapping[str, Any] | None,
    threshold: float | None = None,
    kernel: int | None = None,
    offset: float | str | None = None,
    refine: str | None = None,
    source: str | None = None,
    isolated_threshold: float | str | None = None,
    support_radius: float | None = None,
) -> dict[str, Any]:
    """Point-extraction options: the given ones, else the checkpoint's ``extraction`` (training),
    else the authors' ``obj_threshold`` (converted checkpoints), else 0.2 / 3 / 0 / none.
    ``refine="none"`` forces no refinement.

    Every value is checked, whether given or saved (``source`` names the checkpoint in the
    message): ``threshold`` in (0, 1) (peak scores are probabilities: 0 keeps every local
    maximum of the background, 1 or more finds nothing), ``kernel`` an odd int >= 1, ``offset``
    a finite number or ``"center"``, ``refine`` none, quadratic or softargmax. Neighbour support
    (:mod:`dotloc.neighbour_support`): ``isolated_threshold`` above ``threshold`` and below 1
    (``"none"`` turns a saved one off; default: the checkpoint's, else off), ``support_radius``
    a positive number of pixels (else 20).

    Raises:
        ConfigError: a value out of range or of the wrong type, naming the option.
    """
    hparams = dict(hparams or {})
    saved = dict(hparams.get("extraction") or {})
    official = dict(hparams.get("official") or {})
    origin = {"threshold": threshold, "kernel": kernel, "offset": offset, "refine": refine}
    if threshold is None:
        threshold = saved.get("threshold", official.get("obj_threshold", 0.2))
    options = {
        "threshold": threshold,
        "kernel": kernel if kernel is not None else saved.get("kernel", 3),
        "offset": offset if offset is not None else saved.get("offset", 0.0),
        "refine": refine if refine is not None else saved.get("refine"),
    }
    if options["refine"] in ("none", "None", ""):
        options["refine"] = None
    for name, value in options.items():
        if origin[name] is None and source is not None:
            where = f"{source} saves extraction {name} {value!r}, which is not usable"
        else:
            where = f"{name}={value!r}"
        options[name] = _checked(name, value, where)
    from_checkpoint = isolated_threshold is None and saved.get("isolated_threshold") is not None
    if isolated_threshold is None:
        isolated_threshold = saved.get("isolated_threshold")
    if isolated_threshold in ("none", "None", ""):
        isolated_threshold = None
    if support_radius is None:
        support_radius = saved.get("support_radius", DEFAULT_SUPPORT_RADIUS)
    try:
        check_support(options["threshold"], isolated_threshold, support_radius)
    except ConfigError as error:
        if not from_checkpoint:
            raise
        raise ConfigError(
            f"{source or 'the checkpoint'} saves neighbour support (isolated_threshold="
            f"{isolated_threshold}); with threshold={options['threshold']} give a higher "
            f"isolated_threshold=, or isolated_threshold=none to turn support off. ({error})"
        ) from None
    options["isolated_threshold"] = None if isolated_threshold is None else float(isolated_threshold)
    options["support_radius"] = float(support_radius)
    return options


def _checked(name: str, value: Any, where: str) -> Any:
    """``value`` of extraction option ``name`` in its canonical type, or a ConfigError."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if name == "threshold":
        if not (number and 0 < value < 1):
            raise ConfigError(
                f"{where}: the peak threshold must be a score between 0 and 1 (exclusive); "
                f"e.g. threshold=0.2 (the paper's), lower finds more people, higher fewer."
            )
        return float(value)
    if name == "kernel":
        whole = isinstance(value, int) and not isinstance(value, bool)
        if not (whole and value >= 1 and value % 2 == 1):
            raise ConfigError(
                f"{where}: the peak kernel (max-pool window) must be an odd int >= 1; e.g. "
                f"kernel=3 (the paper's)."
            )
        return value
    if name == "offset":
        if value == "center" or (number and math.isfinite(value)):
            return value
        raise ConfigError(
            f"{where}: the point offset must be a finite number of pixels (0: the authors' "
            f"cell corner) or 'center' (the mask cell's centre); e.g. offset=center."
        )
    if value not in REFINES:
        raise ConfigError(
            f"{where}: choose refine=none, quadratic (a parabola through the 3x3 scores) or "
            f"softargmax; known: {', '.join(str(r).lower() for r in REFINES)}."
        )
    return value


EXTRACTION_OPTIONS = (
    "threshold", "kernel", "offset", "refine", "isolated_threshold", "support_radius"
)


def refuse_extraction_options(given: Mapping[str, Any], method: str, instead: str) -> None:
    """Refuse extraction options (``threshold=`` ...) set for a ``method`` that has none.

    Raises:
        ConfigError: one of :data:`EXTRACTION_OPTIONS` in ``given`` is not None.
    """
    for name in EXTRACTION_OPTIONS:
        if given.get(name) is not None:
            raise ConfigError(
                f"{name}={given[name]!r} applies to a model (ckpt= or onnx=), not to {method}; "
                f"{instead}"
            )
