# Baseline in the spirit of siMLPe: DCT over time, MLP blocks, inverse DCT, offsets from the last pose.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: dct_mlp
  dim: 64
  blocks: 4
  norm: layernorm
  spatial_fc: false
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
emotion_source: none
optim:
  name: adamw
  lr: 0.001
  weight_decay: 0.01
scheduler:
  name: cosine
  t_max: ${trainer.max_epochs}
