# What every forecasting data config shares (not a data option: conf/data/*.yaml are). A config
# pulls it in with `defaults: [base/forecast@_here_, _self_]`, sets name and source and overrides
# the rest. Windows of obs_frames observed + pred_frames future frames every stride frames.
_target_: ewarenet.training.datamodules.forecast.ForecastDataModule
name: ???
source: ???             # the reader: a _partial_ call returning gait records
fps: 30.0
channels: 3             # coordinates per joint the data must have (3 = xyz)
obs_frames: 30
pred_frames: 30
stride: 10
coords: last_frame      # global | last_frame | root_relative
split: holdout          # holdout 80/10/10 | paper 90/10 (tested on val)
split_by: subject       # windows of one subject never straddle splits
seed: ${seed}
min_observed: 0.5
batch_size: 64
num_workers: 0
