"""OmegaConf resolvers used by dotloc's configs; the entry points call :func:`register_resolvers`."""

from __future__ import annotations

from typing import Any

from omegaconf import OmegaConf


def _first(*values: Any) -> Any:
    """The first value that is not None (``${dotloc.first:${resume},default}``)."""
    for value in values:
        if value is not None and value != "None":
            return value
    return None


def register_resolvers() -> None:
    """Register dotloc's resolvers with OmegaConf (idempotent): ``${dotloc.first:...}``."""
    if not OmegaConf.has_resolver("dotloc.first"):
        OmegaConf.register_new_resolver("dotloc.first", _first)

