"""Moved to :mod:`dotloc.tracking.coherent_motion`; this old path forwards there (:mod:`dotloc.video.moved`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.tracking import coherent_motion
    from dotloc.video.moved import forwarded

    return forwarded(coherent_motion, name, __name__)
