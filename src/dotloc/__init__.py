"""dotloc: point localisation of people in high-resolution drone imagery.

The public API is imported lazily, so that ``import dotloc.data.synthetic`` and the other
light submodules do not pay for torch and the encoders.
"""

from __future__ import annotations

from typing import Any

from dotloc.errors import DotlocError

__version__ = "0.1.0"

_LAZY = {
    "build_model": "dotloc.models",
    "load_official_checkpoint": "dotloc.models.official",
    "load_model": "dotloc.checkpoint",
    "predict_points": "dotloc.inference",
}

__all__ = [
    "DotlocError",
    "__version__",
    "build_model",
    "load_model",
    "load_official_checkpoint",
    "predict_points",
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'dotloc' has no attribute {name!r}")
