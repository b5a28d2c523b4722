# @package _global_
# Table 4 row "PDL, no PD": the PDL loss with bilinear interpolation (the paper's "Dot").
defaults:
  - override /loss: pdl

pd: false
