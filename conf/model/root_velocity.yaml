# Baseline: the last observed pose, carried along the root's mean velocity over the observed window.
# Nothing to train: train.py evaluates it. Every learned forecaster must beat it.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: root_velocity
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
