"""Score point tracks the way the published trackers are scored (uav-dot-track, DroneCrowd).

    python src/eval_tracks.py tracks=runs/tracks gt=data/flights/test
    python src/eval_tracks.py tracks=runs/tracks data=upcount data.root=/datasets/UP-COUNT-TRACK
    python src/eval_tracks.py tracks=runs/tracks data=dronecrowd data.root=/datasets/DroneCrowd
    python src/eval_tracks.py tracks=runs/tracks gt=... threshold=0.0   # the anchors' CLEAR setting

``gt=`` holds ``<seq>/gt/gt.txt`` + ``<seq>/seqinfo.ini`` (the MOTChallenge layout of
UP-COUNT-TRACK); ``tracks=`` holds one ``<seq>.txt`` per sequence (TrackEval's tracker files,
e.g. from src/track.py). Writes ``metrics.json`` (HOTA, DetA, AssA, MOTA, IDF1, ID switches from
TrackEval; T-mAP / T-AP@10,15,20 of the DroneCrowd toolkit; Tr-MAE, Tr-nMAE, video MAE / RMSE /
WRAE) and ``per_sequence.csv`` into the run directory (logs/eval_tracks/runs/<date>_<time>).
See docs/tracking.md for how points are scored as boxes, and conf/eval_tracks.yaml.

The program is dotloc.entry_points.eval_tracks, installed as dotloc-eval-tracks.
"""

from dotloc.entry_points.eval_tracks import main

if __name__ == "__main__":
    main()
