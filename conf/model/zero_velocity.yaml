# Baseline: everyone freezes at the last observed pose. Nothing to train: train.py evaluates it.
_target_: ewarenet.tasks.forecast.ForecastTask
_convert_: all
model:
  name: zero_velocity
pred_frames: ${oc.select:data.pred_frames,30}
horizons: [5, 10, 15, 30]
