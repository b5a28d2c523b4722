# python src/eval.py ckpt=PATH | preds=DIR | baseline=blob  [data=upcount|dronecrowd|synthetic|points_csv] [key=value ...]
# Scores one method on one split; writes predictions/<stem>_loc.txt, metrics.json,
# per_sequence.csv and lap_curve.png (and blob_tuning.csv for the baseline) into the run
# directory (logs/eval/runs/<date>_<time>). See src/eval.py for the paper's commands.
defaults:
  - inference: default    # ckpt, baseline, strategy, tiles, threshold ... (shared with predict)
  - _self_
  - paths: default
  - hydra: default
  - data: synthetic

task_name: eval

# Exactly one of ckpt= (a dotloc checkpoint), baseline=blob (tuned on val, evaluated on
# split) and preds= (conf/inference/default.yaml has the first two and the inference options).
preds: null               # a folder of <image stem>_loc.txt files (any method); needs only labels

split: test               # val | test (train too for preds=)
mode: toolkit             # toolkit (the published protocol, quirks included) | strict
thresholds: null          # distance thresholds in px; null: 1..25 (L-mAP is their mean)
relative: false           # also the toolkit's thresholds relative to the frame's shorter side

# The L-mAP's percentile bootstrap interval (metrics.json lmap_ci95): test sequences are drawn
# with replacement (frames of a sequence are not independent), or frames when the split has
# fewer than 10 sequences; unit= sequence | frame forces one. n_boot=0: no interval.
bootstrap:
  n_boot: 1000
  unit: auto
  level: 0.95
  seed: 0

# preds=: a labelled image without prediction file: error | empty (no detections) | skip
missing: error
write_predictions: true   # ckpt= and baseline=: write predictions/<stem>_loc.txt
jpeg_decoder: auto        # auto (simplejpeg, else OpenCV) | simplejpeg | opencv | nvjpeg (on the
                          # CUDA GPU; only with data.num_workers=0: loader workers decode on the CPU)
overwrite: false          # hydra.run.dir= holding another run's records: refused; true: replace them

# baseline=blob: the grid searched on the val split (dotloc.baselines.tune_blob_detector).
blob:
  sigmas: [1.0, 1.5, 2.0, 3.0, 4.0]
  thresholds: [0.005, 0.01, 0.02, 0.04, 0.08]   # DoG response thresholds (grey levels / 255)
  polarities: [dark]        # dark | bright heads
  channel: green            # green | grey
  select_by: lmap           # lmap (scale by L-mAP, threshold by F1@5) | f1
  max_val_images: null      # tune on this many val images spread over the split; null: all
