"""Moved to :mod:`dotloc.tracking.video_counter`; this old path forwards there (:mod:`dotloc.video.moved`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.tracking import video_counter
    from dotloc.video.moved import forwarded

    return forwarded(video_counter, name, __name__)
