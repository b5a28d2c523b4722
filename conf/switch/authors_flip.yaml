# @package _global_
# The authors' A.Flip() of albumentations 1.x: one of horizontal, vertical or both, with
# p 0.5 (half the samples unflipped), in place of independent h and v flips.
variant: authors_flip
data:
  augment:
    flip_mode: authors
