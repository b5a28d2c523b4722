# @package _global_
# Table 3 row "Dot + SW": a model without a stem (factor 1, model=stemless), trained on random
# tiles of the frame at native resolution, evaluated with strategy=sliding_window (4x4 tiles for
# 4K, 2x2 for Full HD). Set data.train_crop to the tile size: frame size / tiles (UP-COUNT:
# [960, 544]).
defaults:
  - override /loss: pdl
  - override /model: stemless

pd: false
data:
  train_crop: ???
# Validation and test run with the same tiles as eval (strategy=sliding_window): on whole
# frames a tile-trained model finds thousands of points, so checkpoint selection and early
# stopping would follow a meaningless score (README Results). [2, 2] for Full HD.
evaluation:
  tiles: [4, 4]
