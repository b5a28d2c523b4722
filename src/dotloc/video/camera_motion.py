"""Moved to :mod:`dotloc.tracking.camera_motion`; this old path forwards there (:mod:`dotloc.video.moved`)."""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    from dotloc.tracking import camera_motion
    from dotloc.video.moved import forwarded

    return forwarded(camera_motion, name, __name__)
