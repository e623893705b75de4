"""The generic ``.npz`` format for users' own gaits, and a writer so any reader's output can be saved in it.

The format (its arrays, shapes and dtypes) is ``ewarenet.contract.gait_file``'s, which reads a
file's arrays and checks them as a whole; this module turns them into records, one gait at a time.

A folder of such files is read file by file (sorted); keys are ``<file stem>/<track_id or index>``, so
two gaits of one file with one ``track_id`` are an error (a key two files share is prefixed with the
file's path under the folder, ``folder.unique_keys``). Gaits must be real (complex is an error, not
a silently dropped imaginary part) and finite once cast to float32 wherever the mask says observed.
numpy and the standard library only.
"""
from __future__ import annotations

import logging
from collections.abc import Sequence
from functools import partial
from pathlib import Path

import numpy as np

from ewarenet.contract.gait_file import ID_FIELDS, read_gait_arrays

from ..records import (UNKNOWN_EMOTION, DataError, GaitRecord, ReadResult, Skip, as_data_error, nonfinite_problem,
                       to_float32)
from ..skeleton import NUM_EMOTIONS, NUM_JOINTS
from .folder import check_fps, check_on_error, list_files, read_folder

log = logging.getLogger(__name__)

READER_VERSION = 1   # bump whenever the records this module produces change (the cache key)


def read_npz(path: str | Path, *, fps: float = 30.0, on_error: str = "raise") -> ReadResult:
    """The gaits of one file (module docstring); ``fps`` where the file has none. With
    ``on_error="skip"`` a broken gait is ``Skip(path, place, problem)``; a broken file raises."""
    path = Path(path)
    check_on_error(on_error)
    fps = check_fps(fps)
    z = read_gait_arrays(path)
    g = z["gaits"]
    n, t = g.shape[:2]
    if z["unknown"]:
        log.warning("%s: ignoring unknown arrays %s", path, z["unknown"])
    mask, length, emotion = z["mask"], z["length"], z["emotion"]
    ids = {k: z[k] for k in ID_FIELDS}
    fps = z["fps"] if z["fps"] is not None else fps
    sids = [{k: (str(v[i]) if v is not None else "") for k, v in ids.items()} for i in range(n)]
    keys = _gait_keys(path, [sid["track_id"] for sid in sids])
    out = ReadResult([], [])
    for i in range(n):
        where = f"gaits[{i}]"
        try:
            ti = int(length[i]) if length is not None else t
            if not 1 <= ti <= t:
                raise DataError(path, f"length[{i}]", f"length {ti} outside [1, {t}]")
            gi, bad3 = to_float32(g[i, :ti])
            mi = None if mask is None else mask[i, :ti].copy()
            bad = bad3.any(-1)
            if bad.any():
                if mi is None or (bad & mi).any():
                    fr, j = np.argwhere(bad if mi is None else bad & mi)[0]
                    v = g[i, fr, j][bad3[fr, j]][0]
                    raise DataError(path, where, f"{int(bad.sum())} non-finite joints (first at frame {fr}, joint {j}: "
                                    f"{float(v)!r} {nonfinite_problem(v)})"
                                    + ("" if mi is None else " where the mask says observed"))
                gi[bad] = 0.0                 # NaN only where unobserved: a hole, not an error
            e = int(emotion[i]) if emotion is not None else UNKNOWN_EMOTION
            if not (e == UNKNOWN_EMOTION or 0 <= e < NUM_EMOTIONS):
                raise DataError(path, f"emotion[{i}]", f"emotion {e} is not -1 or 0..{NUM_EMOTIONS - 1}")
            sid = sids[i]
            out.records.append(GaitRecord(
                key=keys[i], gait=gi, mask=mi, emotion=e, fps=fps,
                subject=sid["subject"] or sid["track_id"], sequence=sid["sequence"] or sid["track_id"],
                source=str(path), meta={"index": i, "track_id": sid["track_id"]}))
        except Exception as exc:  # noqa: BLE001 - one broken gait never loses the others under "skip"
            err = as_data_error(exc, path, where)
            if on_error == "raise":
                raise err
            out.skipped.append(Skip(err.path, err.where, err.problem))
    return out


def _gait_keys(path: Path, track_ids: list[str]) -> list[str]:
    """``<stem>/<track_id or index>`` per gait; two gaits with one key are a DataError naming both."""
    keys: list[str] = []
    first: dict[str, int] = {}
    for i, tid in enumerate(track_ids):
        key = f"{path.stem}/{tid or i}"
        if key in first:
            j = first[key]
            what = (f"duplicate track_id {tid!r} for gaits[{j}] and gaits[{i}]" if track_ids[j] == tid else
                    f"gaits[{j}] and gaits[{i}] would both get key {key!r} (a track_id equal to the index of a "
                    "gait without one)")
            raise DataError(path, "track_id", f"{what}; each gait needs its own id")
        first[key] = i
        keys.append(key)
    return keys


def read_npz_dir(root: str | Path, *, fps: float = 30.0, on_error: str = "raise",
                 cache_dir: str | Path | None = None) -> ReadResult:
    """One ``.npz`` file, or every ``*.npz`` under a folder (recursive, symlinked folders followed,
    sorted). With ``on_error="skip"`` a broken file is ``Skip(path, "file", ...)`` and a broken
    symbolic link ``Skip(link, "symlink", ...)``. A key that occurs in more than one file (two
    ``walks.npz`` in two folders) is prefixed with the file's path under the folder. ``cache_dir``:
    reuse a folder's previous result with the same ``READER_VERSION``, options and files (names
    and contents); None = no cache. A single file is read as ``read_npz`` reads it."""
    root = Path(root)
    check_on_error(on_error)
    fps = check_fps(fps)
    if root.is_file():
        return read_npz(root, fps=fps, on_error=on_error)
    if not root.is_dir():
        raise DataError(root, "", "no such file or folder (expected a .npz file or a folder of them)")
    files, not_listed = list_files(root, lambda name: name.endswith(".npz"))
    if not files:
        raise DataError(root, "", f"no .npz files in this folder ({len(not_listed)} broken symbolic links)")
    return read_folder("npz", READER_VERSION, partial(read_npz, fps=fps, on_error=on_error), files, root,
                       {"fps": fps, "on_error": on_error}, on_error=on_error, cache_dir=cache_dir,
                       listing_skips=not_listed)


def write_npz(path: str | Path, records: Sequence[GaitRecord]) -> Path:
    """Save records (any reader's output) in the generic format, padded to the longest gait."""
    if not records:
        raise ValueError("no records to write")
    cs = {r.gait.shape[-1] for r in records}
    fpss = {float(r.fps) for r in records}
    if len(cs) != 1:
        raise ValueError(f"records mix coordinate sizes {sorted(cs)}; write them to separate files")
    if len(fpss) != 1:
        raise ValueError(f"records mix frame rates {sorted(fpss)}; write them to separate files")
    n, t, c = len(records), max(r.num_frames for r in records), cs.pop()
    gaits = np.zeros((n, t, NUM_JOINTS, c), np.float32)
    mask = np.zeros((n, t, NUM_JOINTS), bool)
    for i, r in enumerate(records):
        gaits[i, :r.num_frames] = r.gait
        mask[i, :r.num_frames] = True if r.mask is None else r.mask
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        path, gaits=gaits, mask=mask, length=np.array([r.num_frames for r in records], np.int64),
        emotion=np.array([r.emotion for r in records], np.int64), fps=np.float64(fpss.pop()),
        track_id=np.array([r.key for r in records]), subject=np.array([r.subject or r.key for r in records]),
        sequence=np.array([r.sequence or r.key for r in records]))
    return path
