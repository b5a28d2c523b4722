# @package _global_
# Cross-dataset evaluation (the paper's last table): train on one dataset, test on the other.
# Default: train on UP-COUNT, test on DroneCrowd; swap with data=dronecrowd test_data=upcount
# (see sweeps/cross_dataset.sh for the grid). The test set keeps its own frame size; the model
# keeps its reduction factor and its training normalisation.
defaults:
  - upcount_paper
  - override /test_data: dronecrowd

experiment_name: cross_dataset
tags: [paper, cross-dataset]
