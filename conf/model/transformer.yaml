# The emotion-gated transformer forecaster, CPU size (178k parameters). Paper size: transformer_paper.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: transformer
  d_model: 64
  heads: 4
  enc_layers: 2
  dec_layers: 2
  ff: 128
  dropout: 0.1
  gating: multiply          # multiply (the paper) | none (a plain Trajectory-Transformer-style model)
  decoding: parallel        # parallel | autoregressive (teacher forcing + scheduled sampling, KV cache)
  sampling_prob: 0.5
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
emotion_source: ecn         # ecn (the emotion network on the observed window) | labels | none
ecn_path: null              # an emotion run's export/ecn.pt; null with emotion_source=ecn: train.py
                            # trains one first (the ecn block of train.yaml) into <run>/ecn/
optim:
  name: adamw
  lr: 0.001
  weight_decay: 0.01
scheduler:
  name: cosine
  t_max: ${trainer.max_epochs}
