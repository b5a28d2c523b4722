# @package _global_
# A third stage of the reference detector with hard negatives: the committed reference's weights
# trained on 36 more epochs of the stream with, in every family, extra person-sized things that
# have no head (bins, coloured shapes, chairs, dogs, head-sized blobs, bollards, manhole covers:
# dotloc.data.synthetic.distractors.HARD_NEGATIVES at 3 x their rates per 100 m^2). On the
# validation flights the reference's false points are mostly such things (docs/results.md).
#   python src/train.py experiment=synthetic_reference_hard
defaults:
  - synthetic_reference_continued

experiment_name: synthetic_reference_hard
tags: [synthetic_reference, hard_negatives]
seed: 11
init_weights: ${paths.root_dir}/results/synthetic_reference/synthetic_reference.fp16.ckpt
data:
  stream:
    hard_negatives: 3.0
trainer:
  max_epochs: 36
