# @package _global_
# A trained sub-cell offset head (CenterNet L1, dotloc.losses.offset); its offsets are taken
# from the cell centre (f - 1) / 2.
variant: offset_head
loss:
  offset_weight: 1.0
extraction:
  offset: center
