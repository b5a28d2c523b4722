"""Names that moved from :mod:`dotloc.video` to :mod:`dotloc.tracking`.

Tracking has one home, :mod:`dotloc.tracking`: the tracker (``Track``, ``Tracker``), its camera
motion, coherent motion and appearance, and :class:`~dotloc.tracking.video_counter.VideoCounter`,
which drives a tracker over a video. :mod:`dotloc.video` keeps video I/O, telemetry, camera
geometry, ground mapping and line counting, and imports nothing of tracking. The old paths
still work: ``from dotloc.video import Tracker`` and the old module paths
(``dotloc.video.camera_motion``, ``.appearance``, ``.coherent_motion``, ``.video_counter``) are
*lazy forwards*, an import inside a module's ``__getattr__`` that runs when the name is first
asked for, with a DeprecationWarning naming the new home (:func:`dotloc.forwarding.forwarded`).
"""

from __future__ import annotations

#: Name asked of ``dotloc.video`` -> the module of :mod:`dotloc.tracking` that holds it.
MOVED_NAMES = {
    "Track": "tracker",
    "Tracker": "tracker",
    "CameraMotionEstimator": "camera_motion",
    "FrameResult": "video_counter",
    "VideoCounter": "video_counter",
    "VideoResult": "video_counter",
}
