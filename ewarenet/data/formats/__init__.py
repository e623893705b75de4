"""Dataset readers: one module per on-disk format, each returning ``records.ReadResult``.

Readers depend on numpy, h5py and the standard library only (never torch), so data can be
checked and converted without the training stack. ``folder`` holds what folder-level readers
share, and ``folder.read_folder`` is how each ``read_*_dir`` reads: the ``fps`` / ``on_error``
checks, listing (symlinked folders followed), parallel reading with a progress bar under the
``on_error`` policy, keys made unique across files, and the cache. ``ntu_skeleton`` is the NTU
``.skeleton`` text format (tokenizer and parser); ``ntu`` is the reader built on it.
"""
from .ewalk_h5 import (
    EWALK_LABEL_MAP,
    STEP_CODE_LABEL_MAP,
    find_ewalk_pairs,
    read_ewalk_dir,
    read_ewalk_h5,
    resolve_label_map,
)
from .npz import read_npz, read_npz_dir, write_npz
from .ntu import NTU_TRAIN_SUBJECTS, WALKING_ACTIONS, list_ntu_files, read_missing_list, read_ntu_dir, read_ntu_file
from .posetrack import WALKING_BAND, list_posetrack_files, read_posetrack_dir, read_posetrack_file

__all__ = [
    "EWALK_LABEL_MAP", "STEP_CODE_LABEL_MAP", "find_ewalk_pairs", "read_ewalk_dir", "read_ewalk_h5",
    "resolve_label_map",
    "read_npz", "read_npz_dir", "write_npz",
    "NTU_TRAIN_SUBJECTS", "WALKING_ACTIONS", "list_ntu_files", "read_missing_list", "read_ntu_dir", "read_ntu_file",
    "WALKING_BAND", "list_posetrack_files", "read_posetrack_dir", "read_posetrack_file",
]
