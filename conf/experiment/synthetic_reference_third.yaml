# @package _global_
# The reference detector's third stage: the second stage's weights trained on 36 more epochs of
# fresh frames from the same stream (seed 11, so the stream renders other frames again), with
# the second stage's schedule. Its last epoch, with the operating point the validation flights
# chose (threshold 0.25, neighbour support 0.45 within 24 px), is the committed
# results/synthetic_reference/synthetic_reference.fp16.ckpt. 50 minutes on 2 CPU cores beside
# another training.
#   python src/train.py experiment=synthetic_reference_third init_weights=<stage-2 run dir or weights file>
# init_weights defaults to latest: the newest finished run under logs/ (stage 2, if it ran last).
defaults:
  - synthetic_reference_continued

experiment_name: synthetic_reference_third
tags: [synthetic_reference, third]
seed: 11
trainer:
  max_epochs: 36
