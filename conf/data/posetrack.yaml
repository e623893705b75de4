# PoseTrack 2018 / 2021 annotations, exactly as shipped: data/posetrack/ holds the per-video JSON
# files (e.g. data/posetrack/annotations/train/000001_bonn_train.json). 2D image pixels (C = 2,
# y down) with the visibility mask; no depth is invented. There are no action labels: tracks are
# kept when their root speed, in body heights per second, lies inside speed_band. The gate's
# emotion network must then be a 2D one: python train.py data=posetrack data@ecn.data=synthetic_2d
defaults:
  - base/forecast@_here_
  - _self_
name: posetrack
source:
  _target_: ewarenet.data.formats.posetrack.read_posetrack_dir
  _partial_: true
  root: ${paths.data_dir}/posetrack
  split: null           # train | val | test: only files under a folder of that name; null = all
  gaps: split           # split a track at missing frames, or mask them
  max_gap: 1            # frame-id step that still counts as consecutive (val/test annotate sparsely)
  min_frames: 2
  fps: 30.0
  speed_band: [0.25, 3.0]   # walking to running; null keeps every track
  on_error: raise
  workers: 0
  progress: true
  cache_dir: ${paths.root_dir}/.ewarenet_cache
channels: 2             # image-space x, y
obs_frames: 16          # PoseTrack training videos annotate about 30 consecutive frames
pred_frames: 14         # (16 in / 14 out, as the SoMoF benchmark)
stride: 2
split_by: sequence      # by video: PoseTrack18 has no identity across videos
