# The same forecaster with emotion gating off: a plain Trajectory-Transformer-style model, the
# ablation that shows what emotion adds.
defaults:
  - transformer
  - _self_
net:
  gating: none
emotion_source: none
