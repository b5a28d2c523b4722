"""Moved to :mod:`dotloc.track.track_task` (the tracking program sits above inference and
tracking); this old path forwards there with a DeprecationWarning."""

from __future__ import annotations

import warnings
from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.track import track_task

    if name.startswith("__") or not hasattr(track_task, name):
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(
        f"{__name__}.{name} moved to dotloc.track.track_task.{name}; import it from there.",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(track_task, name)
