# @package _global_
# The third stage with hard negatives: as synthetic_reference_third, with extra person-sized
# things that have no head in every family (bins, coloured shapes, chairs, dogs, head-sized
# blobs, bollards, manhole covers: dotloc.data.synthetic.distractors.HARD_NEGATIVES at 3 x their
# rates per 100 m^2). The second stage's false points on the validation flights are mostly such
# things; trained beside the third stage from the same weights and seed, it did not beat it on
# the validation flights (docs/results.md), so the committed reference is the third stage.
#   python src/train.py experiment=synthetic_reference_hard init_weights=<stage-2 run dir or weights file>
defaults:
  - synthetic_reference_third

experiment_name: synthetic_reference_hard
tags: [synthetic_reference, hard_negatives]
data:
  stream:
    hard_negatives: 3.0
