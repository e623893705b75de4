# The paper's size (as the Trajectory Transformer): d_model 512, 8 heads, 6 + 6 layers,
# feed-forward 2048, dropout 0.1; Adam (0.9, 0.999), lr 0.009 with 10% decay every 250 epochs.
# A GPU job: python train.py model=transformer_paper trainer=gpu
defaults:
  - transformer
  - _self_
net:
  d_model: 512
  heads: 8
  enc_layers: 6
  dec_layers: 6
  ff: 2048
  dropout: 0.1
optim:
  name: adam
  lr: 0.009
  betas: [0.9, 0.999]
  weight_decay: 0.0
scheduler:
  name: step
  step_size: 250
  gamma: 0.9
