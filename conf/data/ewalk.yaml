# EWalk (342 real gaits): put features.h5 + labels.h5 (or features_ewalk.h5 + labels_ewalk.h5)
# in data/ewalk/. Labels 0..3 are mapped into the canonical order (happy, sad, angry, neutral):
# the key-name evidence (specs/datasets.md) gives 0=Happy, 1=Angry, 2=Sad, 3=Neutral.
defaults:
  - base/emotion@_here_
  - _self_
name: ewalk
source:
  _target_: ewarenet.data.formats.ewalk_h5.read_ewalk_dir
  _partial_: true
  root: ${paths.data_dir}/ewalk
  files: null           # null = every features*.h5 with its labels*.h5 in the folder
  label_map: [happy, angry, sad, neutral]   # the emotion of file label 0, 1, 2, 3
  labels_from_keys: false
  on_error: raise       # raise | skip (skips are logged and counted in split.json)
  fps: 30.0
  cache_dir: null       # e.g. ${paths.root_dir}/.ewarenet_cache: keep the read, keyed on the files' contents
split_by: subject       # the actor the key names (001_Angry, ale_walk_an_1_fin: 51 actors x 4 gaits in
                        # EWalk; formats/actors.py); keys that name nobody are their own group
batch_size: 32
