# @package _global_
# Table 4 row "PDL, PD": the PDL loss with Pixel Distill (the paper's "Dot + PD").
defaults:
  - override /loss: pdl

pd: true
