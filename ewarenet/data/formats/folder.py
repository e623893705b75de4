"""What every folder reader shares: the checks of its common options (``on_error``, ``fps``),
listing a dataset folder (directory symlinks followed), parallel reading with a progress bar under
the ``on_error`` policy, keys made unique across files, and a cache keyed by the reader's version,
its config and the files' contents, so a second run starts in seconds. ``read_folder`` strings
these together: it is how every ``read_*_dir`` reads its files.

The cache is one ``.npz`` per key, loaded with ``allow_pickle=False``: the record arrays plus a
JSON header for everything else. Loading it can never run code, whoever wrote the file.

numpy and the standard library only (tqdm for the bar when installed).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import tempfile
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..records import DataError, GaitRecord, ReadResult, Skip, as_data_error

log = logging.getLogger(__name__)

ON_ERROR = ("raise", "skip")
CACHE_FORMAT = 1   # bump when the cache layout below changes


# --- options every reader shares: a bad value is a config error (ValueError), not bad data --------

def check_on_error(on_error: str) -> str:
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error must be one of {ON_ERROR}, got {on_error!r}")
    return on_error


def check_positive(name: str, value: object) -> float:
    """``value`` as a float, or a ValueError naming ``name`` unless it is a finite number > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return v


def check_fps(fps: object) -> float:
    """The frame rate a reader stamps on its records (every reader's ``fps`` option)."""
    return check_positive("fps", fps)


# --- listing ------------------------------------------------------------------------------------

def list_folder(root: str | Path, match: Callable[[str], bool], *, expected: str,
                recursive: bool = True) -> tuple[Path, list[Path], list[Skip]]:
    """(``root`` as a Path, ``list_files(root, match)``): a DataError naming the folder, ending
    with ``expected`` (what the reader looks for), where ``root`` is missing or not a folder."""
    rootp = Path(root)
    if not rootp.is_dir():
        state = "is not a folder" if rootp.exists() else "not found"
        raise DataError(rootp, "folder", f"{state}; {expected}")
    return (rootp, *list_files(rootp, match, recursive=recursive))


def list_files(root: str | Path, match: Callable[[str], bool], *,
               recursive: bool = True) -> tuple[list[Path], list[Skip]]:
    """(files under ``root`` whose name satisfies ``match``, sorted; skips for broken links).

    Directory symlinks are followed (Python 3.11's ``rglob`` silently does not, so a linked-in
    ``nturgb+d_skeletons/`` would vanish). Every real folder is listed once, so a link to an
    ancestor cannot loop and a second link to the same folder cannot duplicate records. A
    dangling link is a ``Skip(link, "symlink", ...)``: whatever it pointed at is not read.
    Paths stay under ``root`` as given (links are not resolved), so keys and sources do not move.
    """
    root = Path(root)
    files: list[Path] = []
    skipped: list[Skip] = []
    seen: set[tuple[int, int]] = set()
    todo = [root]
    while todo:
        d = todo.pop()
        try:
            st = d.stat()
            entries = sorted(os.scandir(d), key=lambda e: e.name)
        except OSError as e:
            skipped.append(Skip(str(d), "folder", f"cannot list: {e.strerror or e}"))
            log.warning("%s: cannot list this folder (%s); not read", d, e)
            continue
        if (st.st_dev, st.st_ino) in seen:
            log.info("%s: folder already listed through another path (a symlink); not read twice", d)
            continue
        seen.add((st.st_dev, st.st_ino))
        for e in entries:
            p = d / e.name
            if e.is_symlink() and not p.exists():
                skipped.append(Skip(str(p), "symlink", f"broken symbolic link (-> {os.readlink(p)}); not read"))
                log.warning("%s: broken symbolic link (-> %s); not read", p, os.readlink(p))
            elif e.is_dir():              # follows symlinks
                if recursive:
                    todo.append(p)
            elif e.is_file() and match(e.name):
                files.append(p)
    return sorted(files), skipped


# --- reading ------------------------------------------------------------------------------------

def _progress(iterable, total: int, desc: str, enabled: bool):
    if not enabled:
        return iterable
    try:
        from tqdm.auto import tqdm
    except ImportError:  # the bar is a nicety, never a requirement
        return iterable
    return tqdm(iterable, total=total, desc=desc, unit="file", mininterval=1.0)


def _guarded(args):
    fn, path = args
    try:
        return fn(path), None
    except Exception as e:  # noqa: BLE001 - whatever broke in one file must not lose the others
        return None, as_data_error(e, path, "file")


def read_files(read_one: Callable[[Path], ReadResult], files: Sequence[Path], *, on_error: str = "raise",
               workers: int = 0, progress: bool = True, desc: str = "reading") -> ReadResult:
    """Apply ``read_one`` (a picklable, module-level function) to every file and merge the results.

    Any exception in one file (a DataError, or whatever else a malformed file provokes) stops the
    read as a DataError naming the file (``on_error="raise"``) or becomes a counted file-level
    skip (``"skip"``); the other files' records are kept either way until the stop. ``workers``:
    0 = one per CPU (serial below 8 files), 1 = serial, n = n processes. Order is the files' order.
    """
    check_on_error(on_error)
    files = [Path(f) for f in files]
    n_workers = (os.cpu_count() or 1) if workers == 0 else int(workers)
    jobs = [(read_one, f) for f in files]
    out = ReadResult([], [])
    if n_workers > 1 and len(files) >= 8:
        with ProcessPoolExecutor(max_workers=n_workers) as pool:
            results = pool.map(_guarded, jobs, chunksize=max(1, len(files) // (n_workers * 16)))
            _merge(out, _progress(results, len(files), desc, progress), files, on_error)
    else:
        _merge(out, _progress(map(_guarded, jobs), len(files), desc, progress), files, on_error)
    return out


def _merge(out: ReadResult, results, files, on_error) -> None:
    for path, (res, err) in zip(files, results):
        if err is not None:
            if on_error == "raise":
                raise err
            log.warning("skipping %s", err)
            # a file-level skip: the whole file is gone, whatever line its error was on
            reason = f"{err.where}: {err.problem}" if err.where and err.where != "file" else err.problem
            out.skipped.append(Skip(err.path, "file", reason))
            continue
        out.records.extend(res.records)
        out.skipped.extend(res.skipped)


def unique_keys(result: ReadResult, root: Path) -> None:
    """Prefix every key that occurs in more than one file with its file's path under ``root``
    (without the suffix: ``annotations/val/000001_bonn/`` ...), in place. Keys within one file are
    the reader's to keep unique; ``subject`` and ``sequence`` stay, so splits keep the copies together."""
    counts = Counter(r.key for r in result.records)
    clash = {k for k, c in counts.items() if c > 1}
    if not clash:
        return
    log.warning("%s: %d keys occur in more than one file; prefixing them with the file's path", root, len(clash))
    for r in result.records:
        if r.key in clash:
            r.key = f"{Path(os.path.relpath(r.source, root)).with_suffix('').as_posix()}/{r.key}"


def read_folder(name: str, reader_version: int, read_one: Callable[[Path], ReadResult], files: Sequence[Path],
                root: Path, config: dict, *, on_error: str, workers: int = 1, progress: bool = False,
                cache_dir: str | Path | None = None, listing_skips: Iterable[Skip] = (),
                key_files: Sequence[Path] | None = None, desc: str | None = None) -> ReadResult:
    """How every folder reader reads: ``read_one`` over ``files`` (``read_files``: ``on_error``,
    ``workers``, ``progress``), keys made unique across files (``unique_keys``), the whole result
    cached (``cached``: keyed by ``name``, ``reader_version``, ``config`` and the contents of
    ``key_files``, default ``files``; ``config`` must hold every option that changes the records,
    ``on_error`` included). ``listing_skips`` (broken links, misnamed files: found while listing,
    so never cached) come after the files' own skips."""
    def build() -> ReadResult:
        res = read_files(read_one, files, on_error=on_error, workers=workers, progress=progress, desc=desc or name)
        unique_keys(res, root)
        return res

    res = cached(name, reader_version, config, files if key_files is None else key_files, root, cache_dir, build)
    return ReadResult(list(res.records), list(res.skipped) + list(listing_skips))


# --- the cache ----------------------------------------------------------------------------------

def _digest(path: Path) -> str:
    """A hash of the file's bytes (SHA-256: hardware-accelerated on most CPUs, several times faster
    than blake2b here); an unreadable file keys on its error, which the reader then reports."""
    try:
        with open(path, "rb") as fh:
            return hashlib.file_digest(fh, "sha256").hexdigest()
    except OSError as e:
        return f"unreadable: {e.strerror or e}"


def cache_key(name: str, reader_version: int, config: dict, files: Sequence[Path], root: Path) -> str:
    """Changes whenever the reader version, its config, the root folder or any input file's name or
    content changes. The root counts both as given and resolved: records' ``source`` paths are
    built from the root as given, and a copy of a folder elsewhere is another dataset."""
    root = Path(root)
    files = [Path(f) for f in files]
    with ThreadPoolExecutor(max_workers=min(8, os.cpu_count() or 1)) as pool:  # hashlib releases the GIL
        digests = list(pool.map(_digest, files))
    stats = [[os.path.relpath(f, root), d] for f, d in zip(files, digests)]
    blob = json.dumps({"format": CACHE_FORMAT, "name": name, "reader_version": reader_version, "config": config,
                       "root": str(root), "resolved_root": str(root.resolve()), "files": stats},
                      sort_keys=True, default=str)
    return hashlib.sha1(blob.encode()).hexdigest()[:20]


_ARRAY_FIELDS = ("gait", "mask")
_JSON_FIELDS = tuple(f.name for f in dataclasses.fields(GaitRecord) if f.name not in _ARRAY_FIELDS)


def _encode(result: ReadResult, header: dict) -> dict[str, np.ndarray]:
    """The result as arrays for ``np.savez``: gaits and masks concatenated over frames (one array per
    coordinate count), every other field in a JSON ``header`` member. Raises TypeError/ValueError
    where a record would not come back identical (non-JSON meta, a tuple, a non-float32 gait)."""
    recs = []
    gaits: dict[int, list[np.ndarray]] = {}
    masks: list[np.ndarray] = []
    for r in result.records:
        if r.gait.dtype != np.float32 or r.gait.ndim != 3 or (r.mask is not None and r.mask.dtype != bool):
            raise TypeError(f"record {r.key!r}: gait must be float32 (T, J, C) and mask bool")
        row = {f: getattr(r, f) for f in _JSON_FIELDS}
        row.update(frames=r.num_frames, channels=int(r.gait.shape[-1]), has_mask=r.mask is not None)
        recs.append(row)
        gaits.setdefault(row["channels"], []).append(r.gait)
        if r.mask is not None:
            masks.append(r.mask)
    skipped = [[s.path, s.where, s.reason] for s in result.skipped]
    doc = {**header, "records": recs, "skipped": skipped}
    text = json.dumps(doc, allow_nan=True)
    back = json.loads(text)
    if back["records"] != recs or back["skipped"] != skipped:
        raise ValueError("record fields do not survive JSON unchanged (tuples, non-string dict keys, NaN?)")
    arrays = {f"gaits_c{c}": np.concatenate(g) for c, g in gaits.items()}
    if masks:
        arrays["masks"] = np.concatenate(masks)
    arrays["header"] = np.frombuffer(text.encode(), np.uint8)
    return arrays


def _decode(z) -> tuple[dict, ReadResult]:
    """Inverse of ``_encode`` from an open ``np.load``; raises on anything inconsistent."""
    doc = json.loads(bytes(z["header"]).decode())
    arrays = {k: z[k] for k in z.files if k != "header"}
    cursors = dict.fromkeys(arrays, 0)
    records = []

    def take(member: str, n: int) -> np.ndarray:
        a, start = arrays[member], cursors[member]
        if start + n > len(a):
            raise ValueError(f"member {member!r} holds fewer frames than the header lists")
        cursors[member] = start + n
        return a[start:start + n]

    for row in doc["records"]:
        n, c = int(row["frames"]), int(row["channels"])
        if n < 1:
            raise ValueError(f"record {row.get('key')!r} lists {n} frames")
        gait = take(f"gaits_c{c}", n)
        mask = take("masks", n) if row["has_mask"] else None
        if gait.dtype != np.float32 or gait.ndim != 3 or gait.shape[-1] != c or \
                (mask is not None and (mask.dtype != bool or mask.shape != gait.shape[:2])):
            raise ValueError(f"record {row.get('key')!r}: unexpected array dtype or shape")
        records.append(GaitRecord(gait=gait, mask=mask, **{f: row[f] for f in _JSON_FIELDS}))
    if any(cursors[k] != len(a) for k, a in arrays.items()):
        raise ValueError("arrays hold more frames than the header lists")
    return doc, ReadResult(records, [Skip(*s) for s in doc["skipped"]])


def cache_info(path: str | Path) -> dict:
    """The header of a cache file (format, name, reader_version, key, config), without its records."""
    with np.load(path, allow_pickle=False) as z:
        doc = json.loads(bytes(z["header"]).decode())
    return {k: v for k, v in doc.items() if k not in ("records", "skipped")}


def _load_cache(path: Path, name: str, reader_version: int, key: str) -> ReadResult | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            doc, result = _decode(z)
    except Exception as e:  # noqa: BLE001 - any unreadable cache (truncated, crafted, pickled) is rebuilt
        log.warning("%s: cache %s unreadable (%s: %s); ignoring it and rebuilding", name, path, type(e).__name__, e)
        return None
    if (doc.get("format"), doc.get("reader_version"), doc.get("key")) != (CACHE_FORMAT, reader_version, key):
        log.warning("%s: cache %s is from another reader version or cache format; rebuilding", name, path)
        return None
    log.info("%s: loaded %d records from cache %s", name, len(result.records), path)
    return result


def _write_cache(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write under a unique temporary name, then rename: concurrent builders never share a
    half-written file, and a reader sees either no cache or a whole one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cached(name: str, reader_version: int, config: dict, files: Sequence[Path], root: Path,
           cache_dir: str | Path | None, build: Callable[[], ReadResult]) -> ReadResult:
    """Return ``build()``, from ``cache_dir`` when a cache with the same key exists.

    A cache from another reader version, config, root or file content never matches its key; one
    that cannot be parsed or whose stored version disagrees is logged and rebuilt, never trusted.
    A cache that cannot be written is logged and the built result returned. ``cache_dir=None``
    disables caching.
    """
    if cache_dir is None:
        return build()
    key = cache_key(name, reader_version, config, files, root)
    path = Path(cache_dir) / f"{name}-{key}.npz"
    if path.is_file():
        hit = _load_cache(path, name, reader_version, key)
        if hit is not None:
            return hit
    result = build()
    header = {"format": CACHE_FORMAT, "name": name, "reader_version": reader_version, "key": key, "config": config}
    try:
        _write_cache(path, _encode(result, header))
    except (OSError, TypeError, ValueError) as e:
        log.warning("%s: could not write cache %s (%s: %s); continuing without it", name, path, type(e).__name__, e)
    return result
