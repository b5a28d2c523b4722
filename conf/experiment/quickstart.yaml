# @package _global_
# The main job on a new machine: generates the synthetic drone-crowd set if needed (about
# 15 s), trains a small Dot + PD model on the CPU and tests its best checkpoint, all in about
# 13.5 minutes on 2 cores (README Quickstart has its scores and their records). Random encoder
# initialisation, so it needs no download.
#   python src/train.py experiment=quickstart
defaults:
  - override /data: synthetic
  - override /encoder: resnet18
  - override /loss: pdl

experiment_name: quickstart
tags: [quickstart]
pd: true
encoder:
  weights: null
data:
  batch_size: 8
  num_workers: 2
  # Train on 512x256 crops of the 512x288 frames: 256 is a multiple of 32 * f = 128, so the
  # network pads nothing in training and the canvas augmentation (data.augment.canvas_p) shows
  # it frames that end anywhere from its input's edge to half-way in. Trained on whole 512x288
  # frames, which the network always pads by the same 96 rows, a model learns that edge and
  # fires on frames of other sizes (benchmarks/bench_sizes.py, README "Frame sizes").
  train_crop: [512, 256]
optimizer:
  lr: 1.0e-3            # from random initialisation 1e-3 learns much faster than the paper's 3e-4
# One frame of reference for targets, matching and extraction (docs/results.md
# "The PDL objectness geometry"): a head at x (float pixels, pixel i spanning [i, i + 1)) is
# drawn on cell floor(x / f), whose middle is col * f + f / 2. L_obj matches peaks there
# (loss.match_offset=center) and points are read there (extraction.offset = f / 2 = 2 px at
# f = 4). The paper configs keep the authors' corner matching and offset 0.
loss:
  match_offset: center
extraction:
  offset: 2.0
trainer:
  max_epochs: 40
monitor:
  metric: val/lmap
  patience: 20
