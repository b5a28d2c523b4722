# @package _global_
# The quickstart with a recipe whose checkpoints are stable: one linear
# warm-up + cosine decay over the whole run instead of the authors' per-epoch cosine (whose
# learning rate is back at its peak at every epoch end, when validation chooses the checkpoint),
# and an EMA of the weights that validation, checkpoints and the test use.
#   python src/train.py experiment=quickstart_stable
defaults:
  - quickstart
  - override /callbacks: [default, ema]

experiment_name: quickstart_stable
tags: [quickstart, stable_recipe]
scheduler:
  name: warmup_cosine
  warmup_epochs: 1
callbacks:
  ema:
    # The quickstart's epochs are 24 steps (192 frames, batch 8), 960 in all: an average over
    # ~33 steps (half-life ~1 epoch). The default 0.999 would still hold 40 % of the weights of
    # step 100 at the end, before the network has learned anything.
    decay: 0.97
    start_step: 48
