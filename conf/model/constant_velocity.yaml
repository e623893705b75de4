# Baseline: every joint keeps its mean velocity over the last `window` observed frames.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: constant_velocity
  window: 5
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
