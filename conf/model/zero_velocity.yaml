# Baseline: everyone freezes at the last observed pose. Nothing to train: train.py evaluates it.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: zero_velocity
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
