"""Dataset readers: one module per on-disk format, each returning ``records.ReadResult``.

Readers depend on numpy, h5py and the standard library only (never torch), so data can be
checked and converted without the training stack.
"""
from .ewalk_h5 import (
    EWALK_LABEL_MAP,
    STEP_CODE_LABEL_MAP,
    find_ewalk_pairs,
    read_ewalk_dir,
    read_ewalk_h5,
    resolve_label_map,
)

__all__ = [
    "EWALK_LABEL_MAP",
    "STEP_CODE_LABEL_MAP",
    "find_ewalk_pairs",
    "read_ewalk_dir",
    "read_ewalk_h5",
    "resolve_label_map",
]
