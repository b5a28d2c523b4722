# @package _global_
# The reference detector fine-tuned towards sparse, cluttered flights: started from the
# reference's weights, trained on a stream with half its sequences segments of flights, three in
# ten with no or almost no people and twice the fixed set's person-sized things that are not
# people, at half the learning rate with one warm-up + cosine decay. init_weights= names another
# starting point.
#   python src/train.py experiment=synthetic_reference_sparse
defaults:
  - synthetic_reference

experiment_name: synthetic_reference_sparse
tags: [synthetic_reference, sparse]
init_weights: ${paths.root_dir}/results/synthetic_reference/synthetic_reference.fp16.ckpt
data:
  stream:
    flight_fraction: 0.5
    empty_fraction: 0.3
    distractor_density: 2.0
optimizer:
  lr: 1.5e-4
trainer:
  max_epochs: 40
