"""Moved to :mod:`dotloc.tracking.appearance`; this old path forwards there (:mod:`dotloc.video.moved`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.tracking import appearance
    from dotloc.video.moved import forwarded

    return forwarded(appearance, name, __name__)
