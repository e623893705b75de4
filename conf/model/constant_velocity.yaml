# Baseline: every joint keeps its mean velocity over the last `window` observed frames.
defaults:
  - base/forecast@_here_
  - _self_
net:
  name: constant_velocity
  window: 5
