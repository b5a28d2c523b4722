# python src/track.py ckpt=PATH input=PATH [tracker=dotloc|dotloc_plus|norfair] [key=value ...]
# input: a video, a folder of frames, a MOTChallenge sequence (img1/ + seqinfo.ini, e.g. a
# synthetic flight or an UP-COUNT-TRACK sequence) or a folder of such sequences.
# Writes tracks/<seq>.txt (MOTChallenge / TrackEval tracker files), per sequence the video
# outputs of src/predict.py (annotated.mp4, positions / crossings CSV + GeoJSON), summary.json
# and, for inputs with gt/gt.txt, metrics.json + per_sequence.csv (as src/eval_tracks.py).
defaults:
  - _self_
  - paths: default
  - hydra: default
  - tracker: dotloc

task_name: track

input: ???
out: null               # output folder; null: this run's Hydra directory (logs/track/runs/...)
overwrite: false        # a run directory or out= holding another run's records: refused; true: replace them

# Detections: model (exactly one of ckpt / onnx / baseline, as src/predict.py) or simulated
# (from the input's ground truth with misses, false positives and jitter: for measuring trackers)
detections: model
ckpt: null              # a checkpoint file, a training run's directory or latest
allow_nonfinite: false  # load a checkpoint with NaN / inf weights (a diverged run) anyway
onnx: null
baseline: null
blob:
  sigma: 2.0
  threshold: 0.02
  polarity: dark
simulate:               # detections=simulated (dotloc.tracking.simulate.DetectionNoise)
  miss: 0.1             # probability a person is not detected in a frame
  false_positives: 2.0  # false detections per frame (Poisson mean)
  jitter: 1.5           # pixels (standard deviation per axis)
  seed: 0

strategy: full
tiles: [4, 4]
overlap: 0
threshold: null
kernel: null
offset: null
refine: null
isolated_threshold: null
support_radius: null
input_size: null
batch_size: 4
device: auto
half: null

max_frames: null        # stop each sequence after this many frames
altitude_m: null        # flight altitude for the metric gate when seqinfo.ini has none
focal_px: null          # ground px per metre = focal_px / altitude; null: the DJI Mini 2 at
                        # 3840 px (dotloc.video.camera); give your frames' focal length otherwise

video:
  outputs: true         # the VideoCounter outputs per sequence (positions, crossings, video)
  write_video: true     # annotated.mp4
  line_y: null          # threshold line row for the crossing counts; null: frame centre

evaluate: true          # inputs with gt/gt.txt: score the tracks (metrics.json)
evaluation:
  threshold: 0.5        # CLEAR / Identity IoU threshold (see conf/eval_tracks.yaml)
