# STEP's synthetic CVAE gaits (features_CVAEGCN_*.h5 / features4DCVAEGCN.h5) in data/step_cvae/,
# labelled by the emotion word in each key (00003_Happy). Keys with STEP's extra words (Emo0,
# Emo4) have no canonical emotion and are skipped and counted. Their keys name no actor, so
# split_by: subject (inherited) keeps each generated gait its own group.
defaults:
  - ewalk
  - _self_
name: step_cvae
source:
  root: ${paths.data_dir}/step_cvae
  label_map: null
  labels_from_keys: true
