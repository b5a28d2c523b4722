"""Moved to :mod:`dotloc.track.track_task` (the tracking program sits above inference and
tracking); this old path forwards there with a DeprecationWarning (:mod:`dotloc.forwarding`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.track import track_task

    return forwarded(track_task, name, __name__)
