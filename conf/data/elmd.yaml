# E-Gait's ELMD part (1,835 relabelled Edinburgh Locomotion Mocap gaits): features_ELMD.h5 +
# labels_ELMD.h5 in data/elmd/. Same labelling pipeline as EWalk, so the same label map.
defaults:
  - ewalk
  - _self_
name: elmd
source:
  root: ${paths.data_dir}/elmd
  files: [features_ELMD.h5]
