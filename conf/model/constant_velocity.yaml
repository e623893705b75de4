# Baseline: every joint keeps its mean velocity over the last `window` observed frames.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: constant_velocity
  window: 5
pred_frames: ${oc.select:data.pred_frames,30}
horizons: [5, 10, 15, 30]
