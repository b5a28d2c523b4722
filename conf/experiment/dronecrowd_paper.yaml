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
  batch_size: 8
  train_every_nth: 4
trainer:
  max_epochs: 100
monitor:
  metric: val/f1@5
  mode: max
  patience: 20
