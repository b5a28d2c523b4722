# @package _global_
# Gaussian target size from the expected head size at the frame's altitude.
variant: altitude_sigma
targets:
  sigma_mode: altitude
