# @package _global_
# Pixel Distill without its Coordinate Attention.
variant: no_ca
model:
  stem_options:
    coordinate_attention: false
