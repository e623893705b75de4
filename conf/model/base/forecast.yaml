# What every forecasting model shares; a model yaml starts from it (not a model to select):
#   defaults:
#     - base/forecast@_here_     # base/trained@_here_ for a model with parameters (adds the optimiser)
#     - _self_
#   net:
#     name: <the name its file registers>     # ewarenet/models/<name>.py, see ewarenet/models/registry.py
#     ...                                       # the model's own arguments
_target_: ewarenet.training.tasks.forecast.ForecastTask
_convert_: all
net:
  name: ???
obs_frames: ${oc.select:data.obs_frames,30}
pred_frames: ${oc.select:data.pred_frames,30}
channels: ${oc.select:data.channels,3}
horizons: [5, 10, 15, 30]
