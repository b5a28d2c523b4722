# @package _global_
# Table 3 row "Dot + SW": a model without a stem (factor 1), trained on random tiles of the frame
# at native resolution, evaluated with strategy=sliding_window (4x4 tiles for 4K, 2x2 for Full
# HD). Set data.train_crop to the tile size: frame size / tiles (UP-COUNT: [960, 544]).
defaults:
  - override /loss: pdl

pd: false
model:
  stem: none
  factor: 1
data:
  train_crop: ???
# Validation during training runs on whole frames, which a model trained on tiles handles badly
# (README Results: validation L-mAP about 2 on whole frames, test L-mAP 44.7 with 4x4 tiles),
# so early stopping on it would end the run: train the full budget, then score with tiles
#   python src/eval.py ckpt=<run>/checkpoints/best-*.ckpt strategy=sliding_window tiles=[4,4]
# (best is still chosen by the whole-frame score; last.ckpt is the other reasonable choice).
monitor:
  patience: 1000
