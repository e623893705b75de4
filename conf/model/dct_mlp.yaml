# Baseline in the spirit of siMLPe: DCT over time, MLP blocks, inverse DCT, offsets from the last pose.
defaults:
  - base/trained@_here_
  - _self_
net:
  name: dct_mlp
  dim: 64
  blocks: 4
  norm: layernorm
  spatial_fc: false
emotion_source: none
