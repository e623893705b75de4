# Baseline: everyone freezes at the last observed pose. Nothing to train: train.py evaluates it.
defaults:
  - base/forecast@_here_
  - _self_
net:
  name: zero_velocity
