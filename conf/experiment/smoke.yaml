# @package _global_
# Seconds-long end-to-end run for tests and for checking an install: python train.py experiment=smoke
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
