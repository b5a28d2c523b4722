"""OmegaConf resolvers used by dotloc's configs (registered on import)."""

from __future__ import annotations

from typing import Any

from omegaconf import OmegaConf


def _first(*values: Any) -> Any:
    """The first value that is not None (``${dotloc.first:${resume},default}``)."""
    for value in values:
        if value is not None and value != "None":
            return value
    return None


def register() -> None:
    """Register the resolvers once."""
    if not OmegaConf.has_resolver("dotloc.first"):
        OmegaConf.register_new_resolver("dotloc.first", _first)


register()
