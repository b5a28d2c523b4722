"""Moved to :mod:`dotloc.tracking.video_counter`; this old path forwards there (:mod:`dotloc.forwarding`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.tracking import video_counter

    return forwarded(video_counter, name, __name__)
