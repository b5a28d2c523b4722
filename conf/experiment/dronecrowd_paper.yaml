# @package _global_
# The paper's DroneCrowd model: MiT-B2 with Pixel Distill x2 and PDL, 1920x1080 frames padded
# to 1920x1088, masks 960x544, every 4th training frame, batch 8, up to 100 epochs, early
# stopping on validation F1 at 5 px.
#   python src/train.py experiment=dronecrowd_paper data.root=/datasets/DroneCrowd
defaults:
  - override /data: dronecrowd
  - override /encoder: mit_b2
  - override /loss: pdl

experiment_name: dronecrowd_paper
tags: [paper, dronecrowd]
pd: true
data:
  augment:
    # as the authors' code: A.Flip() (one of h / v / both, 50 % unflipped), no quarter turns
    # (on a 16:9 frame a quarter turn leaves 43.75 % of the canvas black)
    flip_mode: authors
    quarter_turn_p: 0.0
  batch_size: 8
  train_every_nth: 4
trainer:
  max_epochs: 100
monitor:
  metric: val/f1@5
  mode: max
  patience: 20
