# @package _global_
# The reference's second stage on a stream leaning towards sparse, cluttered flights: half the
# sequences segments of flights, three in ten with no or almost no people, twice the fixed set's
# person-sized things that are not people. Measured against synthetic_reference_continued on the
# validation flights, it lost (docs/results.md), so the committed reference is the continued one.
#   python src/train.py experiment=synthetic_reference_sparse init_weights=<stage-1 run dir>
defaults:
  - synthetic_reference_continued

experiment_name: synthetic_reference_sparse
tags: [synthetic_reference, sparse]
data:
  stream:
    flight_fraction: 0.5
    empty_fraction: 0.3
    distractor_density: 2.0
