# Your own gaits in the generic .npz format (ewarenet/formats/npz.py): data/npz/ holds one file
# or a folder of them (or paths.data_dir=... / data.source.root=...).
_target_: ewarenet.datamodules.forecast.ForecastDataModule
name: npz
source:
  _target_: ewarenet.formats.npz.read_npz_dir
  _partial_: true
  root: ${paths.data_dir}/npz
  fps: 30.0             # used for files without an fps array
  on_error: raise       # raise | skip
fps: 30.0
channels: 3             # coordinates per joint the data must have (3 = xyz)
obs_frames: 30
pred_frames: 30
stride: 10
coords: last_frame
split: holdout
split_by: subject       # the file's subject ids (falls back to track_id, then the key)
seed: ${seed}
min_observed: 0.5
batch_size: 64
num_workers: 0
