# Baseline: GRU sequence-to-sequence with residual (velocity) outputs, free-running in training too.
defaults:
  - base/trained@_here_
  - _self_
net:
  name: gru
  hidden: 128
  layers: 1
  dropout: 0.0
  use_emotion: false
  offset_inputs: true
emotion_source: none
