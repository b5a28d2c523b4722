"""Moved to :mod:`dotloc.tracking.camera_motion`; this old path forwards there (:mod:`dotloc.forwarding`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.forwarding import forwarded
    from dotloc.tracking import camera_motion

    return forwarded(camera_motion, name, __name__)
