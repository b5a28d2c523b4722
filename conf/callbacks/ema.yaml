# EMA of the weights (Lightning's WeightAveraging): validation, checkpoints and the test use the
# averaged weights. Add it beside the default callbacks:
#   python src/train.py experiment=quickstart 'callbacks=[default,ema]'
ema:
  _target_: dotloc.training.ema.EMAWeightAveraging
  decay: 0.999          # per optimiser step: an average over ~1000 steps (set it for the run's length)
  start_step: 100       # steps before the first update (which copies the weights)
