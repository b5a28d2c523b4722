"""The tracking program's layer: what ``dotloc-track`` (``src/track.py``) runs.

This package sits on top of :mod:`dotloc.tracking` (the tracker, the detect-and-track loop, MOT
files, tracking metrics) and of :mod:`dotloc.inference`, which builds the detector of
``ckpt=`` / ``onnx=`` / ``baseline=``. It is named after the program, as
``entry_points/track.py`` and ``conf/track.yaml`` are, and holds
:mod:`~dotloc.track.track_task` (:func:`run_track`). The old path
``dotloc.tracking.track_task`` forwards here.
"""

from dotloc.track.track_task import run_track

__all__ = ["run_track"]
