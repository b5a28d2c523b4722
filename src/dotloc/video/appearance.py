"""Moved to :mod:`dotloc.tracking.appearance`; this old path forwards there (:mod:`dotloc.forwarding`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.tracking import appearance

    return forwarded(appearance, name, __name__)
