# Built-in synthetic emotional walkers with global trajectories (like NTU): the default
# forecasting data. 150 frames at 30 fps per walk; windows of 30 observed + 30 future frames.
_target_: ewarenet.datamodules.forecast.ForecastDataModule
name: synthetic_walks
source:
  _target_: ewarenet.synthetic.synthetic_emotion_records
  _partial_: true
  n: 1000
  seed: 0
  frames: 150
  fps: 30.0
  mode: walk
  gaits_per_subject: 4
  style_noise: 1.0
fps: 30.0
channels: 3             # coordinates per joint the data must have (3 = xyz)
obs_frames: 30
pred_frames: 30
stride: 15              # 7 windows per 150-frame walk
coords: last_frame      # global | last_frame | root_relative
split: holdout          # holdout 80/10/10 | paper 90/10 (tested on val)
split_by: subject       # windows of one walker never straddle splits
seed: ${seed}
min_observed: 0.5
batch_size: 128
num_workers: 0
