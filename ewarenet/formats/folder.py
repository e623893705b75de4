"""Reading a whole dataset folder: parallel over files with a progress bar, the ``on_error``
policy, and a cache keyed by the reader's config and version so a second run starts in seconds.

numpy and the standard library only (tqdm for the bar when installed).
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import pickle
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..records import DataError, ReadResult, Skip

log = logging.getLogger(__name__)

ON_ERROR = ("raise", "skip")


def check_on_error(on_error: str) -> str:
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error must be one of {ON_ERROR}, got {on_error!r}")
    return on_error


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
    except DataError as e:
        return None, e


def read_files(read_one: Callable[[Path], ReadResult], files: Sequence[Path], *, on_error: str = "raise",
               workers: int = 0, progress: bool = True, desc: str = "reading") -> ReadResult:
    """Apply ``read_one`` (a picklable, module-level function) to every file and merge the results.

    A DataError in one file stops the read (``on_error="raise"``) or becomes a counted file-level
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


def cache_key(name: str, reader_version: int, config: dict, files: Sequence[Path], root: Path) -> str:
    """Changes whenever the reader version, its config or any input file (name, size, mtime) changes."""
    stats = []
    for f in files:
        st = Path(f).stat()
        stats.append([os.path.relpath(f, root), st.st_size, st.st_mtime_ns])
    blob = json.dumps({"name": name, "reader_version": reader_version, "config": config, "files": stats},
                      sort_keys=True, default=str)
    return hashlib.sha1(blob.encode()).hexdigest()[:20]


def cached(name: str, reader_version: int, config: dict, files: Sequence[Path], root: Path,
           cache_dir: str | Path | None, build: Callable[[], ReadResult]) -> ReadResult:
    """Return ``build()``, from ``cache_dir`` when a cache with the same key exists.

    A cache from another reader version or config never matches its key; one that cannot be read
    or whose stored version disagrees is rebuilt, not trusted. ``cache_dir=None`` disables caching.
    """
    if cache_dir is None:
        return build()
    key = cache_key(name, reader_version, config, files, root)
    path = Path(cache_dir) / f"{name}-{key}.pkl"
    if path.is_file():
        try:
            with path.open("rb") as fh:
                payload = pickle.load(fh)
            if payload.get("reader_version") == reader_version and payload.get("key") == key:
                log.info("%s: loaded %d records from cache %s", name, len(payload["result"].records), path)
                return payload["result"]
            log.warning("%s: cache %s is from another reader version; rebuilding", name, path)
        except Exception as e:  # noqa: BLE001 - any unreadable cache is simply rebuilt
            log.warning("%s: cache %s unreadable (%s); rebuilding", name, path, e)
    result = build()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    with tmp.open("wb") as fh:
        pickle.dump({"reader_version": reader_version, "key": key, "config": config, "result": result}, fh,
                    protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, path)       # atomic: an interrupted write never leaves a half cache
    return result
