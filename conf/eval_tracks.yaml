# python src/eval_tracks.py tracks=DIR gt=DIR | data=upcount|dronecrowd|synthetic data.root=... [key=value ...]
# Scores TrackEval tracker files (<tracks>/<seq>.txt) against MOTChallenge ground truth
# (<gt>/<seq>/gt/gt.txt + seqinfo.ini); writes metrics.json and per_sequence.csv into the run
# directory (logs/eval_tracks/runs/<date>_<time>). See docs/tracking.md.
defaults:
  - _self_
  - paths: default
  - hydra: default
  - optional data: null

task_name: eval_tracks

tracks: ???             # folder of <seq>.txt tracker files (frame, id, left, top, w, h, conf, ...)
gt: null                # folder of <seq>/gt/gt.txt + seqinfo.ini; or data=<dataset> data.root=...
split: test             # data=: the split's sequences (<root>/<split>.txt, MOT17-<split>/, ...)
sequences: null         # only these sequence names; null: every GT sequence
missing: error          # a GT sequence without <seq>.txt: error | empty (no tracks)
out: null               # output folder; null: this run's Hydra directory
overwrite: false        # a run directory or out= holding another run's records: refused; true: replace them

box_size: 20            # points are scored as box_size x box_size boxes centred on them
threshold: 0.5          # CLEAR / Identity IoU match threshold (TrackEval 0.5; the anchors: 0.0)
tap:                    # T-AP / T-mAP (DroneCrowd MOT toolkit)
  thresholds: [0.10, 0.15, 0.20]   # trajectory overlap thresholds; T-mAP is the mean AP
  distance: 25.0        # a track point matches a GT point within this many pixels
  n_frames: null        # GT tracks from frames 1..n only; 300 reproduces the toolkit's cut
