# Baseline: GRU sequence-to-sequence with residual (velocity) outputs, free-running in training too.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: gru
  hidden: 128
  layers: 1
  dropout: 0.0
  use_emotion: false
  offset_inputs: true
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
