# @package _global_
# The reference synthetic-data detector: the quickstart's network and loss with the offset head,
# trained on fresh frames every epoch (data=synthetic_stream: 512 new frames an epoch, a quarter
# of the sequences segments of longer flights, more empty frames and more person-sized things
# that are not people), one warm-up + cosine decay and an EMA of the weights. 67 minutes on 2
# CPU cores (one trains, one renders); resumable (python src/train.py resume=<run dir>). Its
# seed-42 weights are results/synthetic_reference/synthetic_reference.fp16.ckpt; docs/results.md
# has its scores and what the choices rest on.
#   python src/train.py experiment=synthetic_reference
defaults:
  - quickstart
  - override /data: synthetic_stream
  - override /callbacks: [default, ema]

experiment_name: synthetic_reference
tags: [synthetic_reference]
data:
  num_workers: 1         # one core renders, one trains (2-core machines); raise it on more cores
loss:
  offset_weight: 1.0     # the offset head: +4.2 in-style L-mAP on the quickstart (docs/results.md)
extraction:
  offset: center
scheduler:
  name: warmup_cosine    # one decay over the run: the last epochs' checkpoints are stable
  warmup_epochs: 1
callbacks:
  ema:
    decay: 0.995         # 64 steps an epoch: an average over ~200 steps (about 3 epochs)
    start_step: 128
trainer:
  max_epochs: 64
monitor:
  metric: val/lmap
  patience: 1000         # the decay decides the end, not early stopping
