"""The project's ``.npz`` gait format, read with numpy alone and never with pickle: the one reader
behind the training readers (``ewarenet.data.formats.npz``, which turns its arrays into records),
the navigation world's bodies (``ewarenet.navigation.body``) and whatever a consumer (a robot's
perception) writes.

One file holds N gaits of a common padded length T:

| array | shape | dtype | |
| --- | --- | --- | --- |
| ``gaits`` | (N, T, 16, C) | real | required; canonical joint order, C = 3 (metres, y up) or 2 (pixels) |
| ``mask`` | (N, T, 16) | bool | optional, True where observed; NaN is allowed only where False |
| ``length`` | (N,) | int | optional, valid frames per gait (the rest is padding) |
| ``emotion`` | (N,) | int | optional, canonical order (happy, sad, angry, neutral), -1 = unknown |
| ``track_id``, ``subject``, ``sequence`` | (N,) | str or int | optional grouping ids for leak-free splits |
| ``fps`` | () | float | optional (else the reader's ``fps``) |

``read_gait_arrays`` checks the file as a whole (a zip archive, no object arrays, every array's
shape and dtype, ``fps`` a positive scalar) and returns the arrays as stored; what each gait holds
(finite coordinates where observed, a valid length and emotion) is the caller's to check, since a
training reader may skip one broken gait where a consumer refuses the file.
"""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

NUM_JOINTS = 16
ID_FIELDS = ("track_id", "subject", "sequence")
KNOWN = ("gaits", "mask", "length", "emotion", "fps", *ID_FIELDS)


class DataError(ValueError):
    """A file or an entry in it cannot be used. The message names the file and the place."""

    def __init__(self, path: str, where: str, problem: str):
        self.path, self.where, self.problem = str(path), str(where), str(problem)
        super().__init__(f"{self.path}: {self.where}: {self.problem}" if where else f"{self.path}: {self.problem}")

    def __reduce__(self):  # picklable, so errors cross process pools intact
        return (type(self), (self.path, self.where, self.problem))


class MissingFile(DataError, FileNotFoundError):
    """A file that is not there: a DataError and a FileNotFoundError."""


def load_npz(path: str | Path, what: str = "npz file") -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` file, loaded without pickle; a DataError names what is broken
    (``what``: what the file is to the caller, for the message when it is missing)."""
    path = Path(path)
    if not path.is_file():
        raise MissingFile(path, "file", f"{what} not found")
    if not zipfile.is_zipfile(path):       # np.load would otherwise try to unpickle it
        raise DataError(path, "file", "not a readable .npz file (not a zip archive; truncated or another format?)")
    try:
        z = np.load(path, allow_pickle=False)
    except Exception as e:  # noqa: BLE001 - a zip numpy cannot open is a broken file, whatever it raises
        raise DataError(path, "file", f"not a readable .npz file ({type(e).__name__}: {e})") from None
    with z:
        return {name: _member(z, name, path) for name in z.files}


def _member(z, name: str, path: Path) -> np.ndarray:
    header = _header(z, name)
    if header is not None:
        shape, dtype, stored = header
        declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
        if not dtype.hasobject and declared > stored:      # never allocate what the file cannot hold
            raise DataError(path, name, f"its header declares {shape} {dtype} ({declared:,} bytes) but the file "
                                        f"holds {stored:,}: truncated or forged")
    try:
        return z[name]
    except Exception as e:  # noqa: BLE001 - zlib, CRC, EOF, a bad header: all mean a broken array
        if _needs_pickle(z, name):   # object arrays need pickle, which we never enable
            raise DataError(path, name, "object array: cannot be loaded without pickle, which this reader never "
                                        "enables; store ids as str or int arrays") from None
        raise DataError(path, name, f"truncated or corrupt array {name!r} in {path.name} "
                                    f"({type(e).__name__}: {e})") from None


def _header(z, name: str):
    """(shape, dtype, bytes stored after the header) of member ``name``, read without its data; None
    where the header cannot be read (loading it then names the damage)."""
    member = name if name in z.zip.namelist() else f"{name}.npy"
    readers = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
    try:
        with z.zip.open(member) as fh:
            read_header = readers.get(np.lib.format.read_magic(fh))
            if read_header is None:
                return None
            shape, _, dtype = read_header(fh)
            return shape, dtype, z.zip.getinfo(member).file_size - fh.tell()
    except Exception:  # noqa: BLE001 - an unreadable header is for the load to name
        return None


def _needs_pickle(z, name: str) -> bool:
    """Whether member ``name``'s .npy header declares an object dtype (read without loading the data)."""
    header = _header(z, name)
    return header is not None and header[1].hasobject


def read_gait_arrays(path: str | Path, what: str = "npz file") -> dict:
    """The arrays of a gait file, checked as a whole (module docstring): ``gaits`` as stored, ``mask``,
    ``length``, ``emotion`` and each id field as stored or None where absent, ``fps`` (a float, or
    None where absent) and ``unknown`` (the names of arrays the format does not define)."""
    path = Path(path)
    z = load_npz(path, what)
    if "gaits" not in z:
        raise DataError(path, "file", f"no 'gaits' array (found {sorted(z)})")
    g = z["gaits"]
    if g.ndim != 4 or g.shape[2] != NUM_JOINTS or g.shape[3] not in (2, 3):
        raise DataError(path, "gaits", f"expected shape (N, T, 16, C) with C = 2 or 3, got {g.shape}")
    if not np.issubdtype(g.dtype, np.number) or np.iscomplexobj(g):  # a cast would drop the imaginary part
        raise DataError(path, "gaits", f"non-numeric or complex dtype {g.dtype}; coordinates must be real")
    n, t = g.shape[:2]

    def field(name, shape, kind):
        if name not in z:
            return None
        a = z[name]
        if a.shape != shape:
            raise DataError(path, name, f"expected shape {shape}, got {a.shape}")
        if kind == "int" and not np.issubdtype(a.dtype, np.integer):
            raise DataError(path, name, f"expected integers, got dtype {a.dtype}")
        if kind == "bool" and a.dtype != bool:
            raise DataError(path, name, f"expected a boolean mask, got dtype {a.dtype}")
        return a

    out = {"gaits": g, "mask": field("mask", (n, t, NUM_JOINTS), "bool"), "length": field("length", (n,), "int"),
           "emotion": field("emotion", (n,), "int"), **{k: field(k, (n,), "any") for k in ID_FIELDS},
           "fps": None, "unknown": sorted(set(z) - set(KNOWN))}
    if "fps" in z:
        f = z["fps"]
        if f.shape != () or f.dtype.kind not in "iuf" or not np.isfinite(f) or float(f) <= 0:
            raise DataError(path, "fps", f"expected a positive scalar, got {f!r}")
        out["fps"] = float(f)
    return out
