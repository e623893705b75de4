# @package _global_
# The paper's emotion-network protocol: ProxEmo's network at 244 x 244, batch 16, Adam lr 0.009,
# 90/10 train/validation split (tested on validation), fixed view angles. Meant for a GPU:
#   python train.py experiment=paper data=ewalk
defaults:
  - override /data: synthetic
  - override /model: ecn_paper
  - override /trainer: gpu
experiment_supports:      # what the overrides below are written for; train.py refuses anything else
  data: [synthetic, synthetic_2d, ewalk, elmd, step_cvae]
  model: [ecn_paper, ecn_cpu]
data:
  split: paper
  batch_size: 16
  jitter_angles: false
trainer:
  max_epochs: 500
