# Built-in synthetic emotional walkers with global trajectories (like NTU): the default
# forecasting data. 150 frames at 30 fps per walk; windows of 30 observed + 30 future frames.
defaults:
  - base/forecast@_here_
  - _self_
name: synthetic_walks
source:
  _target_: ewarenet.data.synthetic.synthetic_emotion_records
  _partial_: true
  n: 1000
  seed: 0
  frames: 150
  fps: 30.0
  mode: walk
  gaits_per_subject: 4
  style_noise: 1.0
  emotion_future: 0.0   # >0: each walker changes its motion once, emotion-dependently (sad slow
                        # down, angry straighten, happy vary; ewarenet/data/synthetic.py); 1 = default strength
  emotion_future_mode: once   # once: one change per walk | recurring: 1-s episodes every 1-2 s (the gate check)
stride: 15              # 7 windows per 150-frame walk
split_by: subject       # windows of one walker never straddle splits
batch_size: 128
