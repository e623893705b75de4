# NTU RGB+D 60 skeletons, exactly as shipped: data/ntu/ holds the .skeleton files (any folder
# depth, e.g. data/ntu/nturgb+d_skeletons/S001C001P001R001A059.skeleton), optionally with
# NTU_RGBD_samples_with_missing_skeletons.txt. Camera-space metres at 30 fps, global trajectory
# kept; not-tracked joints are masked. The first read is parallel with a progress bar and cached
# in .ewarenet_cache/ (keyed by reader version, config, root folder and file contents).
defaults:
  - base/forecast@_here_
  - _self_
name: ntu
source:
  _target_: ewarenet.data.formats.ntu.read_ntu_dir
  _partial_: true
  root: ${paths.data_dir}/ntu
  actions: [59, 60]     # walking towards / apart from each other; null = every action
  missing_list: null    # path to NTU_RGBD_samples_with_missing_skeletons.txt
  min_track_frames: 12  # Kinect's spurious bodies: tracks of <= 11 frames are dropped
  spread_ratio: 0.8
  fps: 30.0
  on_error: raise       # raise | skip (skipped files/bodies are counted in split.json)
  workers: 0            # 0 = one process per CPU
  progress: true
  cache_dir: ${paths.root_dir}/.ewarenet_cache
# NTU-60 cross-subject protocol: these performers train (10% of them validate), the rest test.
# Use split=holdout (80/10/10 by performer) or split=paper (90/10) instead if you prefer.
split:
  train_subjects: [P001, P002, P004, P005, P008, P009, P013, P014, P015, P016, P017, P018, P019, P025,
                   P027, P028, P031, P034, P035, P038]
  val: 0.1
