# @package _global_
# CBAM attention in the decoder (the follow-up Enhanced UAV-Dot adds it).
variant: cbam
model:
  decoder_attention: cbam
