# EMA of the weights (Lightning's WeightAveraging): validation, checkpoints and the test use the
# averaged weights. Add it beside the default callbacks:
#   python src/train.py experiment=quickstart 'callbacks=[default,ema]'
ema:
  _target_: dotloc.training.ema.EMAWeightAveraging
  decay: 0.999          # per optimiser step; the quickstart takes 500 steps an epoch at batch 8
  start_step: 100
