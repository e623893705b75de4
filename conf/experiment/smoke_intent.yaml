# @package _global_
# The whole intent pipeline in seconds (ECN, then the gated forecaster, then the three artifacts):
#   python train.py experiment=smoke_intent
# On other forecasting data drop the synthetic walkers' size: ~data.source.n ~data.source.frames
experiment_supports:      # what the overrides below are written for; train.py refuses anything else
  data: [synthetic_walks, npz, ntu, posetrack]
  model: [transformer, transformer_nogate, transformer_paper]
  ecn_data: [synthetic, synthetic_2d]
  ecn_model: [ecn_cpu]
data:
  source:
    n: 64
    frames: 80
  stride: 20
  batch_size: 32
model:
  net:
    d_model: 16
    heads: 2
    enc_layers: 1
    dec_layers: 1
    ff: 32
ecn:
  max_epochs: 1
  data:
    source:
      n: 64
    batch_size: 32
  model:
    net:
      channels: [4, 8, 4]
trainer:
  max_epochs: 2
  log_every_n_steps: 1
  enable_progress_bar: false
  enable_model_summary: false
