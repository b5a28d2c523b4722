"""Tracking, in one package: the tracker, its motion models, appearance, stitching, the choice
of tracker, the detect-and-track loop, MOT files and tracking evaluation (docs/tracking.md).

* :mod:`~dotloc.tracking.tracker`, :mod:`~dotloc.tracking.assignment`: point tracking with
  Hungarian matching per connected group of candidates, constant-velocity prediction.
* :mod:`~dotloc.tracking.camera_motion`, :mod:`~dotloc.tracking.coherent_motion`,
  :mod:`~dotloc.tracking.appearance`: camera-motion compensation, coherent first steps, colour
  re-identification.
* :mod:`~dotloc.tracking.trackers`: tracker choice (dotloc's, norfair's; ``conf/tracker/``).
* :mod:`~dotloc.tracking.video_counter`, :mod:`~dotloc.tracking.track_log`,
  :mod:`~dotloc.tracking.run`: the loop of ``src/predict.py`` on a video and ``src/track.py``
  (track, count at the line, map, draw; the rows of a tracks file; inputs as sequences).
* :mod:`~dotloc.tracking.stitching`: offline re-linking of broken tracks (unique people).
* :mod:`~dotloc.tracking.mot`: point tracks in the MOTChallenge layout (UP-COUNT-TRACK):
  ``<seq>/gt/gt.txt`` + ``seqinfo.ini``, tracker files ``<seq>.txt``; points as 20 x 20 boxes.
  :mod:`~dotloc.tracking.flights` writes the synthetic flights through it.
* :mod:`~dotloc.tracking.dronecrowd`: DroneCrowd's trajectory annotations (``anno`` .mat files).
* :mod:`~dotloc.tracking.sources`: ground truth from a folder or a dataset root.
* :mod:`~dotloc.tracking.trackeval_metrics`: HOTA, DetA, AssA, MOTA, IDF1, ID switches (TrackEval).
* :mod:`~dotloc.tracking.tap`: T-AP@tau / T-mAP (DroneCrowd's MOT toolkit).
* :mod:`~dotloc.tracking.counts`: Tr-MAE, Tr-nMAE, video-level MAE / RMSE / WRAE.
* :mod:`~dotloc.tracking.evaluate`: all of them in one report (metrics.json, per_sequence.csv).
* :mod:`~dotloc.tracking.simulate`: detections simulated from ground truth.
* :mod:`~dotloc.tracking.eval_task`: ``src/eval_tracks.py``'s task; ``src/track.py``'s is
  :mod:`dotloc.track.track_task`, a layer above (it builds detectors).
"""

from dotloc.tracking.counts import flight_count_metrics
from dotloc.tracking.evaluate import TrackingReport, evaluate_tracks, write_report
from dotloc.tracking.mot import (
    TrackSet,
    read_gt_root,
    read_gt_sequence,
    read_tracker_file,
    read_tracker_root,
    write_gt_sequence,
    write_tracker_file,
)
from dotloc.tracking.stitching import StitchOptions, stitch_tracks
from dotloc.tracking.tap import TrackAP, track_ap
from dotloc.tracking.tracker import Track, Tracker
from dotloc.tracking.trackers import build_tracker
from dotloc.tracking.video_counter import VideoCounter

__all__ = [
    "StitchOptions",
    "Track",
    "TrackAP",
    "TrackSet",
    "Tracker",
    "TrackingReport",
    "VideoCounter",
    "build_tracker",
    "evaluate_tracks",
    "flight_count_metrics",
    "read_gt_root",
    "read_gt_sequence",
    "read_tracker_file",
    "read_tracker_root",
    "stitch_tracks",
    "track_ap",
    "write_gt_sequence",
    "write_report",
    "write_tracker_file",
]
