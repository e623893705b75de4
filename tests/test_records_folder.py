import pickle
from pathlib import Path

import numpy as np
import pytest

from ewarenet.data.formats.folder import cached, read_files
from ewarenet.data.records import DataError, GaitRecord, ReadResult, check_gait


def test_data_error_pickles_intact():
    e = pickle.loads(pickle.dumps(DataError("a/b.h5", "key 'x'", "NaN")))
    assert isinstance(e, DataError) and (e.path, e.where, e.problem) == ("a/b.h5", "key 'x'", "NaN")
    assert str(e) == "a/b.h5: key 'x': NaN"


def _reader(path: Path) -> ReadResult:      # module level: picklable for the process pool
    text = path.read_text()
    if text.startswith("bad"):
        raise DataError(path, "line 1", "bad header")
    if text.startswith("overflow"):   # a reader bug or an input nobody thought of: not a DataError
        raise OverflowError("Python int too large to convert to C long")
    return ReadResult([GaitRecord(key=path.stem, gait=np.zeros((2, 16, 3), np.float32))])


def _files(folder, bad: int, text: str) -> list:
    """Ten files f0..f9, all "ok" but file ``bad``, which holds ``text``."""
    files = [folder / f"f{i}.txt" for i in range(10)]
    for i, f in enumerate(files):
        f.write_text(text if i == bad else "ok")
    return files


@pytest.mark.parametrize("workers", [1, 2])
def test_read_files_skip_keeps_good_files_and_raise_stops(tmp_path, workers):
    files = _files(tmp_path, 3, "bad")
    res = read_files(_reader, files, on_error="skip", workers=workers, progress=False)
    assert [r.key for r in res.records] == [f"f{i}" for i in range(10) if i != 3]
    assert [(s.where, s.reason) for s in res.skipped] == [("file", "line 1: bad header")]
    with pytest.raises(DataError, match="f3.txt: line 1: bad header"):
        read_files(_reader, files, on_error="raise", workers=workers, progress=False)


@pytest.mark.parametrize("workers", [1, 2])
def test_any_exception_in_one_file_is_a_data_error_naming_it(tmp_path, workers):
    files = _files(tmp_path, 6, "overflow")
    res = read_files(_reader, files, on_error="skip", workers=workers, progress=False)
    assert [r.key for r in res.records] == [f"f{i}" for i in range(10) if i != 6]
    assert [(s.path, s.where, s.reason) for s in res.skipped] == [
        (str(files[6]), "file", "OverflowError: Python int too large to convert to C long")]
    with pytest.raises(DataError, match="f6.txt: file: OverflowError"):
        read_files(_reader, files, on_error="raise", workers=workers, progress=False)


def test_cache_is_keyed_by_version_and_rebuilt_when_corrupt(tmp_path):
    f = tmp_path / "a.txt"
    f.write_text("ok")
    calls = []

    def build():
        calls.append(1)
        return _reader(f)
    cache = tmp_path / "cache"
    for version, expected_calls in ((1, 1), (1, 1), (2, 2)):
        res = cached("t", version, {"x": 1}, [f], tmp_path, cache, build)
        assert len(calls) == expected_calls and res.records[0].key == "a"
    for p in cache.glob("*.npz"):
        p.write_bytes(b"garbage")
    cached("t", 2, {"x": 1}, [f], tmp_path, cache, build)
    assert len(calls) == 3


def test_check_gait_names_the_place():
    g = np.zeros((5, 16, 3))
    g[2, 7, 1] = np.inf
    with pytest.raises(DataError, match=r"x.h5: k: 1 non-finite coordinates \(first at frame 2, joint 7\)"):
        check_gait(g, "x.h5", "k")
    with pytest.raises(DataError, match=r"expected shape \(T, 16, 3\)"):
        check_gait(np.zeros((5, 15, 3)), "x.h5", "k")
