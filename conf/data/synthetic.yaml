# Built-in synthetic emotional walkers (root-centred gait cycles, like EWalk): no download.
defaults:
  - base/emotion@_here_
  - _self_
name: synthetic
source:
  _target_: ewarenet.data.synthetic.synthetic_emotion_records
  _partial_: true
  n: 2000
  seed: 0               # the dataset is fixed; the run seed varies split and training
  frames: 75
  fps: 30.0
  mode: cycle
  gaits_per_subject: 4
  style_noise: 1.0
  min_frames: null
split_by: subject       # a walker's 4 gaits stay in one split (key: one gait, so test walkers also train)
