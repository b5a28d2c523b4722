# @package _global_
# The reference detector's second stage: the first stage's weights (experiment=synthetic_reference)
# trained on 40 more epochs of fresh frames from the same stream, at half the learning rate with
# one warm-up + cosine decay and the EMA. Its seed differs from the first stage's, so the stream
# renders other frames. 65 minutes on 2 CPU cores beside another training. The committed
# results/synthetic_reference/synthetic_reference.fp16.ckpt is this stage's seed-7 model.
#   python src/train.py experiment=synthetic_reference                                          # stage 1
#   python src/train.py experiment=synthetic_reference_continued init_weights=<stage-1 run dir>  # stage 2
# init_weights defaults to latest: the newest finished run under logs/ (stage 1, if it ran last).
defaults:
  - synthetic_reference

experiment_name: synthetic_reference_continued
tags: [synthetic_reference, continued]
seed: 7
init_weights: latest
optimizer:
  lr: 1.5e-4
trainer:
  max_epochs: 40
