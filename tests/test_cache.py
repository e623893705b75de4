"""The reader cache: it can never run code, never serves stale or another folder's records, and
several processes may build it at once."""
from __future__ import annotations

import logging
import multiprocessing
import os
import pickle
import shutil
from pathlib import Path

import numpy as np
import pytest

from ewarenet.data.formats import folder
from ewarenet.data.formats.ntu import read_ntu_dir
from ewarenet.data.formats.posetrack import read_posetrack_dir
from ewarenet.data.records import GaitRecord, ReadResult, Skip
from tests.test_formats_ntu import GOOD, _records_equal, make_corpus
from tests.test_formats_posetrack import _count_reads, _same, make_tree

KW = dict(workers=1, progress=False)


class _Payload:
    """A pickle that writes ``marker`` when loaded: what an attacker would drop into the cache folder."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return exec, (f"open({str(self.marker)!r}, 'w').write('pwned')",)


def test_crafted_files_in_the_cache_folder_never_run_code(tmp_path, monkeypatch, caplog):
    root, cache = tmp_path / "data", tmp_path / "cache"
    make_tree(root, 2, 1)
    reads = _count_reads(monkeypatch)
    first = read_posetrack_dir(root, cache_dir=cache, **KW)
    payload = pickle.dumps(_Payload(tmp_path / "marker"))
    pickle.loads(pickle.dumps(_Payload(tmp_path / "control")))
    assert (tmp_path / "control").exists()              # the payload is live: loading it runs code
    built = sorted(cache.iterdir())
    for p in built:                                     # whatever the cache file's name, it is now a pickle
        p.write_bytes(payload)
    (cache / f"{built[0].stem}.pkl").write_bytes(payload)   # and where the old pickle cache lived

    n = len(reads)
    with caplog.at_level(logging.WARNING, logger="ewarenet.data.formats.folder"):
        second = read_posetrack_dir(root, cache_dir=cache, **KW)
    assert not (tmp_path / "marker").exists()
    _same(first, second)
    assert len(reads) == 2 * n and "unreadable" in caplog.text and "rebuilding" in caplog.text
    assert [p.suffix for p in built] == [".npz"]
    assert folder.cache_info(built[0])["name"] == "posetrack"   # rebuilt as a real cache ...
    _same(first, read_posetrack_dir(root, cache_dir=cache, **KW))
    assert len(reads) == 2 * n                                 # ... and trusted again


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _rewrite(p: Path, **changes) -> None:
    with np.load(p) as z:
        arrays = {k: z[k] for k in z.files}
    arrays.update(changes)
    with open(p, "wb") as fh:
        np.savez(fh, **arrays)


def _bad_header(p: Path) -> None:
    _rewrite(p, header=np.frombuffer(b"{not json", np.uint8))


def _short_gaits(p: Path) -> None:
    with np.load(p) as z:
        g = z["gaits_c2"]
    _rewrite(p, gaits_c2=g[:-3])


def _extra_frames(p: Path) -> None:
    with np.load(p) as z:
        g = z["gaits_c2"]
    _rewrite(p, gaits_c2=np.concatenate([g, g[:2]]))


def _object_member(p: Path) -> None:
    arrays = dict(np.load(p))
    arrays["header"] = np.array([{"format": 1}], dtype=object)
    with open(p, "wb") as fh:
        np.savez(fh, **arrays)


def _wrong_dtype(p: Path) -> None:
    with np.load(p) as z:
        g = z["gaits_c2"]
    _rewrite(p, gaits_c2=g.astype(np.float64))


def _wrong_shape(p: Path) -> None:
    with np.load(p) as z:
        g = z["gaits_c2"]
    _rewrite(p, gaits_c2=g.reshape(len(g), 8, 4))


@pytest.mark.parametrize("corrupt", [_truncate, _bad_header, _short_gaits, _extra_frames, _object_member,
                                     _wrong_dtype, _wrong_shape])
def test_a_cache_that_fails_to_parse_is_logged_and_rebuilt(tmp_path, monkeypatch, caplog, corrupt):
    root, cache = tmp_path / "data", tmp_path / "cache"
    make_tree(root, 2, 1)
    reads = _count_reads(monkeypatch)
    first = read_posetrack_dir(root, cache_dir=cache, **KW)
    n = len(reads)
    (path,) = cache.glob("*.npz")
    corrupt(path)
    with caplog.at_level(logging.WARNING, logger="ewarenet.data.formats.folder"):
        _same(first, read_posetrack_dir(root, cache_dir=cache, **KW))
    assert len(reads) == 2 * n and f"cache {path} unreadable" in caplog.text
    _same(first, read_posetrack_dir(root, cache_dir=cache, **KW))
    assert len(reads) == 2 * n


def _edit_in_place(path: Path) -> None:
    """Change one digit of the first joint line (same size), then restore the mtime."""
    st = path.stat()
    lines = path.read_text().split("\n")
    x = lines[4].split(" ")[0]
    lines[4] = lines[4].replace(x, x[:-1] + ("1" if x[-1] != "1" else "2"), 1)
    path.write_text("\n".join(lines))
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert (path.stat().st_size, path.stat().st_mtime_ns) == (st.st_size, st.st_mtime_ns)


def test_an_edit_with_the_same_size_and_mtime_gives_fresh_records(tmp_path):
    sk = make_corpus(tmp_path / "data")
    cache = tmp_path / "cache"
    kw = dict(on_error="skip", cache_dir=cache, **KW)
    before = read_ntu_dir(sk, **kw)
    edited = sk / f"{GOOD[0]}.skeleton"
    _edit_in_place(edited)
    after = read_ntu_dir(sk, **kw)
    _records_equal(after, read_ntu_dir(sk, on_error="skip", **KW))     # what a fresh read gives
    changed = [a.key for a, b in zip(after.records, before.records) if not np.array_equal(a.gait, b.gait)]
    assert changed and all(k.startswith(edited.stem) for k in changed)


def test_a_copy_at_another_root_is_not_served_the_first_folders_records(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    make_tree(tmp_path / "a", 2, 1)
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    reads = _count_reads(monkeypatch)
    a = read_posetrack_dir(tmp_path / "a", cache_dir=cache, **KW)
    b = read_posetrack_dir(tmp_path / "b", cache_dir=cache, **KW)
    assert len(reads) == 6 and len(list(cache.glob("*.npz"))) == 2
    assert all(r.source.startswith(str(tmp_path / "b")) for r in b.records)
    assert all(s.path.startswith(str(tmp_path / "b")) for s in b.skipped)
    assert [r.key for r in a.records] == [r.key for r in b.records]
    # NTU too (its key always held the root; now the cache does it for every reader)
    for name in ("a", "b"):
        make_corpus(tmp_path / f"ntu_{name}")
    ntu_a = read_ntu_dir(tmp_path / "ntu_a", on_error="skip", cache_dir=cache, **KW)
    ntu_b = read_ntu_dir(tmp_path / "ntu_b", on_error="skip", cache_dir=cache, **KW)
    assert ntu_a.records and all(r.source.startswith(str(tmp_path / "ntu_a")) for r in ntu_a.records)
    assert ntu_b.records and all(r.source.startswith(str(tmp_path / "ntu_b")) for r in ntu_b.records)


# --- the format itself ----------------------------------------------------------------------

def _mixed() -> ReadResult:
    rng = np.random.default_rng(0)
    recs = [
        GaitRecord(key="a", gait=rng.normal(size=(4, 16, 3)).astype(np.float32), emotion=2, fps=25.0,
                   subject="s1", sequence="q", source="x/a", meta={"k": [1, 2.5, None, True], "d": {"n": "v"}}),
        GaitRecord(key="b", gait=rng.normal(size=(3, 16, 2)).astype(np.float32), mask=rng.random((3, 16)) > 0.5,
                   meta={}),
        GaitRecord(key="c", gait=rng.normal(size=(1, 16, 3)).astype(np.float32), mask=np.ones((1, 16), bool)),
    ]
    return ReadResult(recs, [Skip("x/b", "line 3", "bad"), Skip("x/c", "file", "worse")])


def _equal(a: ReadResult, b: ReadResult) -> None:
    assert a.skipped == b.skipped and len(a.records) == len(b.records)
    for x, y in zip(a.records, b.records):
        np.testing.assert_array_equal(x.gait, y.gait)
        assert (x.mask is None) == (y.mask is None) and (x.mask is None or np.array_equal(x.mask, y.mask))
        assert (x.key, x.emotion, x.fps, x.subject, x.sequence, x.source, x.meta) == \
               (y.key, y.emotion, y.fps, y.subject, y.sequence, y.source, y.meta)
        assert y.gait.dtype == np.float32 and (y.mask is None or y.mask.dtype == bool)


@pytest.mark.parametrize("make", [_mixed, lambda: ReadResult([], [Skip("p", "file", "all broken")])])
def test_round_trip(tmp_path, make):
    calls = []

    def build():
        calls.append(1)
        return make()
    for _ in range(2):
        got = folder.cached("t", 1, {"x": [1, None]}, [], tmp_path, tmp_path / "cache", build)
        _equal(make(), got)
    assert len(calls) == 1


@pytest.mark.parametrize("meta", [{"n": np.int64(3)}, {"t": (1, 2)}, {1: "int key"}])
def test_records_that_json_would_alter_are_not_cached(tmp_path, caplog, meta):
    def build():
        return ReadResult([GaitRecord(key="a", gait=np.zeros((2, 16, 3), np.float32), meta=meta)])
    with caplog.at_level(logging.WARNING, logger="ewarenet.data.formats.folder"):
        got = folder.cached("t", 1, {}, [], tmp_path, tmp_path / "cache", build)
    assert got.records[0].meta == meta and "could not write cache" in caplog.text
    assert not list((tmp_path / "cache").glob("*"))       # nothing half-written left behind


def test_an_unwritable_cache_folder_only_costs_the_cache(tmp_path, caplog):
    (tmp_path / "cache").write_text("a file where the folder should be")
    with caplog.at_level(logging.WARNING, logger="ewarenet.data.formats.folder"):
        got = folder.cached("t", 1, {}, [], tmp_path, tmp_path / "cache", _mixed)
    _equal(_mixed(), got)
    assert "could not write cache" in caplog.text


# --- races ----------------------------------------------------------------------------------

def _race_build(root: str, barrier) -> ReadResult:
    barrier.wait(timeout=120)               # all three are building: none found a cache
    return read_posetrack_dir(root, workers=1, progress=False)


def _race(root: str, cache: str, barrier, results) -> None:
    """One of three processes building the same cache. ``os.replace`` waits until all have
    written their temporary file: the interleaving that used to crash two of them."""
    real_replace = os.replace

    def replace_when_all_wrote(src, dst):
        barrier.wait(timeout=120)
        real_replace(src, dst)

    os.replace = replace_when_all_wrote      # this child process only
    res = folder.cached("posetrack", 1, {"race": True}, sorted(Path(root).rglob("*.json")), Path(root), cache,
                        lambda: _race_build(root, barrier))
    results.put([(r.key, r.gait.tobytes(), r.source) for r in res.records])


def test_three_processes_building_one_cache(tmp_path):
    root, cache = tmp_path / "data", tmp_path / "cache"
    make_tree(root, 2, 1)
    ctx = multiprocessing.get_context("spawn")
    barrier, results = ctx.Barrier(3), ctx.Queue()
    procs = [ctx.Process(target=_race, args=(str(root), str(cache), barrier, results)) for _ in range(3)]
    for p in procs:
        p.start()
    got = [results.get(timeout=180) for _ in procs]
    for p in procs:
        p.join(timeout=60)
    assert [p.exitcode for p in procs] == [0, 0, 0]
    assert got[0] == got[1] == got[2] and got[0]
    (path,) = cache.glob("*.npz")                               # one whole cache, no temporary left
    assert sorted(p.name for p in cache.iterdir()) == [path.name]
    files = sorted(root.rglob("*.json"))
    served = folder.cached("posetrack", 1, {"race": True}, files, root, cache, lambda: pytest.fail("not cached"))
    assert [(r.key, r.gait.tobytes(), r.source) for r in served.records] == got[0]
