# @package _global_
# scSE attention in the decoder.
variant: scse
model:
  decoder_attention: scse
