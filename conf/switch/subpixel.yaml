# @package _global_
# Sub-pixel Gaussian targets, read back with quadratic refinement at the cell centre.
variant: subpixel
targets:
  subpixel: true
extraction:
  offset: center
  refine: quadratic
