# A forecasting model with parameters: base/forecast plus the CPU optimiser and schedule.
defaults:
  - forecast@_here_
  - _self_
optim:
  name: adamw
  lr: 0.001
  weight_decay: 0.01
scheduler:
  name: cosine
  t_max: ${trainer.max_epochs}
