# Your own gaits in the generic .npz format (ewarenet/data/formats/npz.py): data/npz/ holds one file
# or a folder of them (or paths.data_dir=... / data.source.root=...).
defaults:
  - base/forecast@_here_
  - _self_
name: npz
source:
  _target_: ewarenet.data.formats.npz.read_npz_dir
  _partial_: true
  root: ${paths.data_dir}/npz
  fps: 30.0             # used for files without an fps array
  on_error: raise       # raise | skip
  cache_dir: null       # e.g. ${paths.root_dir}/.ewarenet_cache: keep the read, keyed on the files' contents
split_by: subject       # the file's subject ids (falls back to track_id, then the key)
