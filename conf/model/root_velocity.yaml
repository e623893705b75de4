# Baseline: the last observed pose, carried along the root's mean velocity over the observed window.
# Nothing to train: train.py evaluates it. Every learned forecaster must beat it.
defaults:
  - base/forecast@_here_
  - _self_
net:
  name: root_velocity
