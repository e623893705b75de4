# @package _global_
# Seconds-long emotion-network run for tests and for checking an install: python train.py experiment=smoke
defaults:
  - override /data: synthetic
  - override /model: ecn_cpu
experiment_supports:      # what the overrides below are written for; train.py refuses anything else
  data: [synthetic, synthetic_2d]
  model: [ecn_cpu]
data:
  source:
    n: 96
  batch_size: 32
model:
  net:
    image_size: [32, 32]
    channels: [4, 8, 4]
trainer:
  max_epochs: 2
  log_every_n_steps: 1
  enable_progress_bar: false
  enable_model_summary: false
