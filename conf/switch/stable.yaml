# @package _global_
# The decay plus an EMA of the weights, as experiment=quickstart_stable.
defaults:
  - decay
  - override /callbacks: [default, ema]

callbacks:
  ema:
    decay: 0.97
    start_step: 48
variant: stable
