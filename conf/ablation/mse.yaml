# @package _global_
# Table 4 row "MSE, no PD": the MSE baseline with bilinear interpolation.
defaults:
  - override /loss: mse

pd: false
