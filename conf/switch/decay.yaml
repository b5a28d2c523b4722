# @package _global_
# One linear warm-up (1 epoch) and one cosine decay over the run, in place of the authors'
# per-epoch cosine.
variant: decay
scheduler:
  name: warmup_cosine
  warmup_epochs: 1
