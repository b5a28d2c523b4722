"""Moved to :mod:`dotloc.tracking.coherent_motion`; this old path forwards there (:mod:`dotloc.forwarding`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.tracking import coherent_motion

    return forwarded(coherent_motion, name, __name__)
