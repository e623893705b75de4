"""What the four folder readers share (``formats.folder``): one check of ``fps`` and ``on_error``,
one "folder not found" error, one ``on_error`` policy with the listing's skips last, keys made
unique across files, and the cache -- the same behaviour whichever reader reads."""
from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from ewarenet.data.formats import ewalk_h5, npz
from ewarenet.data.formats.ewalk_h5 import read_ewalk_dir, read_ewalk_h5
from ewarenet.data.formats.npz import read_npz, read_npz_dir
from ewarenet.data.formats.ntu import read_ntu_dir, read_ntu_file
from ewarenet.data.formats.posetrack import read_posetrack_dir, read_posetrack_file
from ewarenet.data.records import DataError, ReadResult
from tests.test_formats_ewalk import GOOD as EWALK_GOOD, good_pair, write_labels
from tests.test_formats_ntu import _records_equal, pair_walk, write_skeleton
from tests.test_formats_posetrack import multi_track_video, write_posetrack

NTU_NAME = "S001C001P001R001A059.skeleton"


def _npz_file(path: Path, seed: int = 0) -> Path:
    gaits = np.random.default_rng(seed).normal(size=(2, 10, 16, 3))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, gaits=gaits, track_id=np.array(["w0", "w1"]))
    return path


def _ewalk_pair(d: Path) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    return good_pair(d)[0]


# one good file per reader, written into a folder (returns the file), each folder reader and its options
WRITE = {
    "ewalk": _ewalk_pair,
    "npz": lambda d: _npz_file(d / "walks.npz"),
    "posetrack": lambda d: write_posetrack(d / "000342_mpii_test.json", [multi_track_video()]),
    "ntu": lambda d: write_skeleton(d / NTU_NAME, pair_walk(14)),
}
READ_DIR = {"ewalk": read_ewalk_dir, "npz": read_npz_dir, "posetrack": read_posetrack_dir, "ntu": read_ntu_dir}
OPTIONS = {"ewalk": {}, "npz": {}, "posetrack": {"workers": 1, "progress": False},
           "ntu": {"workers": 1, "progress": False}}
HINT = {"ewalk": "features", "posetrack": "*.json", "ntu": ".skeleton"}   # what a folder error says to put there
BROKEN = {  # a file of the reader's kind that cannot be read: name, content, the place and problem it reports
    "ewalk": ("features_bad.h5", b"not HDF5", "file", "features file is not an HDF5 file"),
    "npz": ("bad.npz", b"not a zip", "file", "not a readable .npz file"),
    "posetrack": ("bad.json", b'{"images": [', "line 1 column 13", "not valid JSON"),
    "ntu": ("S001C001P002R001A059.skeleton", b"3\n1\n", "line 2", "file ends after 2 lines"),
}


def read(name: str, root: Path, **kw):
    return READ_DIR[name](root, **OPTIONS[name], **kw)


def _one_file_reader(name: str, tmp_path: Path):
    """The reader of one file, as a function of its options, on a good file."""
    f = WRITE[name](tmp_path)
    return {"ewalk": lambda **kw: read_ewalk_h5(f, f.with_name("labels.h5"), **kw),
            "npz": lambda **kw: read_npz(f, **kw), "posetrack": lambda **kw: read_posetrack_file(f, **kw),
            "ntu": lambda **kw: read_ntu_file(f, **kw)}[name]


# --- options ----------------------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0, -2.5, math.nan, math.inf, "fast", None])
@pytest.mark.parametrize("name", sorted(READ_DIR))
def test_every_reader_rejects_a_bad_fps_with_the_same_error(tmp_path, name, bad):
    WRITE[name](tmp_path)
    message = rf"^fps must be a positive number, got {bad!r}$"
    with pytest.raises(ValueError, match=message):
        read(name, tmp_path, fps=bad)
    with pytest.raises(ValueError, match=message):
        _one_file_reader(name, tmp_path / "one")(fps=bad)


@pytest.mark.parametrize("name", sorted(READ_DIR))
def test_every_reader_takes_a_good_fps_as_a_float(tmp_path, name):
    WRITE[name](tmp_path)
    res = read(name, tmp_path, fps="25")                 # a command-line override may hand over a string
    assert res.records and {(type(r.fps), r.fps) for r in res.records} == {(float, 25.0)}


@pytest.mark.parametrize("name", sorted(READ_DIR))
def test_every_reader_rejects_a_bad_on_error_with_the_same_error(tmp_path, name):
    WRITE[name](tmp_path)
    with pytest.raises(ValueError, match=r"^on_error must be one of \('raise', 'skip'\), got 'ignore'$"):
        read(name, tmp_path, on_error="ignore")


@pytest.mark.parametrize("name", ["ewalk", "posetrack", "ntu"])   # npz's root may also be a file
def test_a_missing_folder_is_the_same_error_for_every_reader(tmp_path, name):
    for path, state in ((tmp_path / "nope", "not found"), (WRITE[name](tmp_path), "is not a folder")):
        with pytest.raises(DataError) as e:
            read(name, path)
        assert (e.value.path, e.value.where) == (str(path), "folder")
        assert e.value.problem.startswith(f"{state}; ") and HINT[name] in e.value.problem


# --- one policy: a broken file costs only itself, the listing's skips come last ---------------

@pytest.mark.parametrize("name", sorted(READ_DIR))
def test_a_broken_file_costs_only_itself_in_every_reader(tmp_path, name):
    WRITE[name](tmp_path)
    good = read(name, tmp_path)
    bad_name, content, where, problem = BROKEN[name]
    bad = tmp_path / bad_name
    bad.write_bytes(content)
    if name == "ewalk":
        write_labels(tmp_path / "labels_bad.h5", {})
    link = tmp_path / f"gone{bad.suffix}"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(DataError) as e:                                      # names the file and the place
        read(name, tmp_path)
    assert (e.value.path, e.value.where) == (str(bad), where) and e.value.problem.startswith(problem)
    res = read(name, tmp_path, on_error="skip")
    _records_equal(ReadResult(res.records, []), ReadResult(good.records, []))   # the good file's records, whole
    new = [s for s in res.skipped if s not in good.skipped]                    # the good file's own skips stay
    assert len(res.skipped) == len(good.skipped) + 2
    assert [(s.path, s.where) for s in new] == [(str(bad), "file"), (str(link), "symlink")]
    assert new[0].reason.startswith(problem if where == "file" else f"{where}: {problem}")


# --- keys: unique across files in every reader ------------------------------------------------

@pytest.mark.parametrize("name", ["npz", "posetrack", "ntu"])
def test_a_key_two_files_share_is_prefixed_with_the_files_path(tmp_path, name):
    f = WRITE[name](tmp_path / "a")
    shutil.copytree(tmp_path / "a", tmp_path / "b")
    one = read(name, tmp_path / "a")
    res = read(name, tmp_path)
    stem = f.name[:-len(f.suffix)]
    want = [f"{d}/{stem}/{r.key}" for d in "ab" for r in one.records]
    assert [r.key for r in res.records] == want
    assert [r.sequence for r in res.records] == [r.sequence for r in one.records] * 2   # the copies stay one group


def test_ewalk_keys_two_files_share_are_prefixed_too(tmp_path):
    good_pair(tmp_path)
    good_pair(tmp_path, "_ELMD")                          # EWalk's folder is flat: two files side by side
    keys = [r.key for r in read("ewalk", tmp_path).records]
    assert keys == [f"{s}/{k}" for s in ("features", "features_ELMD") for k in EWALK_GOOD]


# --- the cache, now for EWalk and .npz folders too --------------------------------------------

def _count(monkeypatch, module, name: str) -> list:
    calls, real = [], getattr(module, name)

    def counting(*args, **kw):
        calls.append(args[0])
        return real(*args, **kw)

    monkeypatch.setattr(module, name, counting)
    return calls


def test_ewalk_cache_serves_a_second_read_and_never_a_stale_label(tmp_path, monkeypatch):
    data, cache = tmp_path / "data", tmp_path / "cache"
    data.mkdir()
    _, labels = good_pair(data)
    reads = _count(monkeypatch, ewalk_h5, "_read_pair")
    first = read_ewalk_dir(data, cache_dir=cache)
    second = read_ewalk_dir(data, cache_dir=cache)
    assert len(reads) == 1 and len(list(cache.glob("ewalk-*.npz"))) == 1
    _records_equal(first, second)
    assert [r.emotion for r in second.records] == [r.emotion for r in read_ewalk_dir(data).records]
    # a relabelled gait (only the labels file changes) is read again, with its new label
    key = next(iter(EWALK_GOOD))
    with h5py.File(labels, "r+") as f:
        f[key][()] = 0
    third = read_ewalk_dir(data, cache_dir=cache)
    assert len(reads) == 3 and third.records[0].emotion == ewalk_h5.EWALK_LABEL_MAP[0] != first.records[0].emotion
    read_ewalk_dir(data, cache_dir=cache, label_map="happy sad angry neutral".split())   # another config
    assert len(reads) == 4


def test_npz_cache_serves_a_second_read_and_rereads_a_changed_file(tmp_path, monkeypatch):
    data, cache = tmp_path / "data", tmp_path / "cache"
    f = _npz_file(data / "walks.npz")
    reads = _count(monkeypatch, npz, "read_npz")
    first = read_npz_dir(data, cache_dir=cache)
    second = read_npz_dir(data, cache_dir=cache)
    assert len(reads) == 1 and len(list(cache.glob("npz-*.npz"))) == 1
    _records_equal(first, second)
    _npz_file(f, seed=1)
    third = read_npz_dir(data, cache_dir=cache)
    assert len(reads) == 2 and not np.array_equal(third.records[0].gait, first.records[0].gait)
    read_npz_dir(data, cache_dir=cache, fps=25.0)
    assert len(reads) == 3


# --- readers never import torch ----------------------------------------------------------------

def test_no_reader_imports_torch_or_the_training_package(tmp_path):
    """Every reader (and what they import: records, skeleton and through it contract.layouts)
    reads one file of its kind in a fresh interpreter without torch, Lightning or Hydra."""
    for name, write in WRITE.items():
        write(tmp_path / name)
    code = (
        "import sys; from pathlib import Path; import ewarenet.data.formats as f; import ewarenet.data.formats.ntu_skeleton\n"
        "d = Path(sys.argv[1])\n"
        "n = [len(r(d / k, **o).records) for k, r, o in (('ewalk', f.read_ewalk_dir, {}), ('npz', f.read_npz_dir, {}),"
        " ('posetrack', f.read_posetrack_dir, {'workers': 1}), ('ntu', f.read_ntu_dir, {'workers': 1}))]\n"
        "bad = sorted({m.split('.')[0] for m in sys.modules} & {'torch', 'lightning', 'pytorch_lightning', 'hydra'})\n"
        "bad += sorted(m for m in sys.modules if m.startswith(('ewarenet.models', 'ewarenet.training.tasks', 'ewarenet.training.datamodules')))\n"
        "print(n, bad); sys.exit(bool(bad) or not all(n))")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=120,
                         cwd=Path(__file__).resolve().parents[1])
    assert res.returncode == 0, res.stdout + res.stderr[-2000:]
