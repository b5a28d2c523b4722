"""Options shared by the commands that run a model: the device and point-extraction settings."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import torch

from dotloc.errors import ConfigError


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
) -> dict[str, Any]:
    """Point-extraction options: the given ones, else the checkpoint's ``extraction`` (training),
    else the authors' ``obj_threshold`` (converted checkpoints), else 0.2 / 3 / 0 / none.
    ``refine="none"`` forces no refinement."""
    hparams = dict(hparams or {})
    saved = dict(hparams.get("extraction") or {})
    official = dict(hparams.get("official") or {})
    if threshold is None:
        threshold = saved.get("threshold", official.get("obj_threshold", 0.2))
    options = {
        "threshold": float(threshold),
        "kernel": int(kernel if kernel is not None else saved.get("kernel", 3)),
        "offset": offset if offset is not None else saved.get("offset", 0.0),
        "refine": refine if refine is not None else saved.get("refine"),
    }
    if options["refine"] in ("none", "None", ""):
        options["refine"] = None
    return options
