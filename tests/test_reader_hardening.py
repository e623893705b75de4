"""Readers under attack: whatever breaks in one file never loses the good files next to it, values
beyond float32 never reach training, symlinked dataset folders are read, and the small format
holes (JSON ``true`` as a coordinate, complex or duplicate-id ``.npz``, a truncated array) are
named errors."""
from __future__ import annotations

import io
import json
import os
import re
import zipfile
from pathlib import Path

import h5py
import numpy as np
import pytest

from ewarenet.data.formats import ewalk_h5, folder
from ewarenet.data.formats.ewalk_h5 import read_ewalk_dir, read_ewalk_h5
from ewarenet.data.formats.npz import read_npz, read_npz_dir
from ewarenet.data.formats.ntu import list_ntu_files, parse_skeleton, read_ntu_dir
from ewarenet.data.formats.posetrack import read_posetrack_dir, read_posetrack_file
from ewarenet.data.records import DataError, check_gait
from tests.test_formats_ewalk import gait48, good_pair, write_features
from tests.test_formats_ntu import pair_walk, skeleton_text, write_skeleton
from tests.test_formats_posetrack import make_tree, multi_track_video, write_posetrack

HUGE = "1" * 5000   # beyond Python's 4,300-digit int-string limit


# --- any exception in one file is a DataError naming it ---------------------------------------

def ntu_folder(root: Path) -> Path:
    """Eight good two-person files (>= 8, so workers=2 really uses a process pool)."""
    for i in range(8):
        write_skeleton(root / f"S001C00{i % 3 + 1}P{i + 1:03d}R001A0{59 + i % 2}.skeleton", pair_walk(14, seed=i))
    return root


def _ntu_lines_with(line: int, text: str) -> str:
    lines = skeleton_text(pair_walk(14)).split("\n")
    lines[line - 1] = text
    return "\n".join(lines)


NTU_BAD = {  # name: (file text, line blamed)
    "frames": (_ntu_lines_with(1, HUGE), "1"),
    "bodies": (_ntu_lines_with(2, HUGE), "2"),
    "joints": (_ntu_lines_with(4, HUGE), "4"),
    # fits int64 but not the int32 per-frame count: read as bodies until the first line that is not one
    "bodies_int32": (_ntu_lines_with(2, "9" * 15), r"\d+"),
}


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("case", sorted(NTU_BAD))
def test_ntu_huge_count_loses_only_its_file(tmp_path, case, workers):
    sk = ntu_folder(tmp_path / "sk")
    text, line = NTU_BAD[case]
    bad = sk / "S003C001P001R001A059.skeleton"
    bad.write_text(text)
    res = read_ntu_dir(sk, on_error="skip", progress=False, workers=workers)
    assert len(res.records) == 16 and {r.sequence for r in res.records} == {f.stem for f in sk.iterdir()} - {bad.stem}
    assert [(Path(s.path).name, s.where) for s in res.skipped] == [(bad.name, "file")]
    assert re.match(rf"line {line}: ", res.skipped[0].reason)
    with pytest.raises(DataError, match=rf"{bad.name}: line {line}: "):
        read_ntu_dir(sk, on_error="raise", progress=False, workers=workers)


def _set_frame_id(doc: dict) -> dict:
    doc["images"][0]["frame_id"] = 10 ** 30
    return doc


def _float_frame_id(doc: dict) -> dict:
    doc["images"][0]["frame_id"] = 1e300
    return doc


@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("break_doc, where", [(_set_frame_id, "images[0]"), (_float_frame_id, "images[0]")])
def test_posetrack_huge_frame_id_loses_only_its_file(tmp_path, break_doc, where, workers):
    files = make_tree(tmp_path, 6, 3)
    good = read_posetrack_dir(tmp_path, workers=1, progress=False)
    bad = files[4]
    bad.write_text(json.dumps(break_doc(json.loads(bad.read_text()))))
    res = read_posetrack_dir(tmp_path, on_error="skip", workers=workers, progress=False)
    assert [r.key for r in res.records] == [r.key for r in good.records if r.source != str(bad)]
    broken = [s for s in res.skipped if s.where == "file"]
    assert [(s.path, s.reason.split(":")[0]) for s in broken] == [(str(bad), where)]
    assert "out of range" in broken[0].reason
    with pytest.raises(DataError, match=rf"{bad.name}: {re.escape(where)}: frame_id .* out of range"):
        read_posetrack_dir(tmp_path, on_error="raise", workers=workers, progress=False)


def test_posetrack_int_beyond_the_digit_limit_is_a_data_error(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    f.write_text(f.read_text().replace('"track_id": 0', f'"track_id": {HUGE}', 1))
    with pytest.raises(DataError, match=r"v.json: file: not valid JSON: .*4300"):
        read_posetrack_file(f)


def _fails_on(key_word: str):
    real = ewalk_h5._read_gait

    def read_gait(f, path, key):
        if key_word in key:
            raise KeyError("an h5py surprise")
        return real(f, path, key)
    return read_gait


def test_ewalk_unexpected_exception_costs_only_its_gait_or_file(tmp_path, monkeypatch):
    good_pair(tmp_path)
    good_pair(tmp_path, "_ELMD")
    monkeypatch.setattr(ewalk_h5, "_read_gait", _fails_on("Sad"))
    res = read_ewalk_h5(tmp_path / "features.h5", tmp_path / "labels.h5", on_error="skip")
    assert [r.key for r in res.records] == ["001_Angry_positions.csv"]
    assert [(s.where, s.reason) for s in res.skipped] == [("002_Sad_positions.csv", "KeyError: 'an h5py surprise'")]
    with pytest.raises(DataError, match=r"features.h5: key '002_Sad_positions.csv': KeyError"):
        read_ewalk_h5(tmp_path / "features.h5", tmp_path / "labels.h5")
    # a failure outside the per-gait loop costs that file only
    monkeypatch.setattr(ewalk_h5, "_keys", lambda f, path, role: 1 / 0 if path.name == "features.h5" else sorted(f))
    res = read_ewalk_dir(tmp_path, on_error="skip")
    assert {r.source for r in res.records} == {str(tmp_path / "features_ELMD.h5")}
    assert [(Path(s.path).name, s.where, s.reason) for s in res.skipped if s.where == "file"] == [
        ("features.h5", "file", "ZeroDivisionError: division by zero")]
    with pytest.raises(DataError, match=r"features.h5: file: ZeroDivisionError"):
        read_ewalk_dir(tmp_path)


# --- values beyond float32 ------------------------------------------------------------------

def test_check_gait_checks_after_the_float32_cast():
    g = np.zeros((5, 16, 3))
    g[3, 9, 2] = -1e39
    with pytest.raises(DataError, match=r"x.h5: k: 1 non-finite coordinates \(first at frame 3, joint 9\); "
                                        r"-1e\+39 is beyond the float32 range"):
        check_gait(g, "x.h5", "k")
    with pytest.raises(DataError, match="complex"):
        check_gait(np.zeros((5, 16, 3), complex), "x.h5", "k")
    assert check_gait(np.full((2, 16, 3), 3e38), "x.h5", "k").dtype == np.float32  # within range: kept


@pytest.mark.parametrize("labels_from_keys", [False, True], ids=["ewalk", "step_cvae"])
def test_h5_value_beyond_float32(tmp_path, labels_from_keys):
    big = gait48(12, 5)
    big[4, 7] = 1e39
    if labels_from_keys:   # STEP's CVAE files: labels from the key words
        f = write_features(tmp_path / "features4DCVAEGCN.h5", {"00001_Happy": gait48(10), "00002_Sad": big})
        kw = dict(labels_from_keys=True)
        bad_key = "00002_Sad"
    else:
        f, lab = good_pair(tmp_path)
        with h5py.File(f, "a") as h:
            h.create_dataset("003_Happy_positions.csv", data=big)
        with h5py.File(lab, "a") as h:
            h.create_dataset("003_Happy_positions.csv", data=np.int32(0))
        kw = dict(labels=lab)
        bad_key = "003_Happy_positions.csv"
    with pytest.raises(DataError, match=rf"{f.name}: key '{bad_key}': .*frame 4, joint 2\); 1e\+39 is beyond"):
        read_ewalk_h5(f, **kw)
    res = read_ewalk_h5(f, on_error="skip", **kw)
    assert bad_key not in {r.key for r in res.records} and len(res.records) >= 1
    assert [s.where for s in res.skipped if "float32" in s.reason] == [bad_key]
    assert all(np.isfinite(r.gait).all() for r in res.records)


def test_ntu_value_beyond_float32_names_the_line(tmp_path):
    lines = skeleton_text(pair_walk(14)).split("\n")
    fields = lines[9].split()          # frame 1, body 1, joint 6
    fields[1] = "-4e38"
    lines[9] = " ".join(fields)
    f = tmp_path / "S001C001P001R001A059.skeleton"
    f.write_text("\n".join(lines))
    with pytest.raises(DataError, match=r"S001C001P001R001A059.skeleton: line 10: joint line: coordinate y = "
                                        r"-4e\+38 is beyond the float32 range"):
        parse_skeleton(f)


def test_posetrack_value_beyond_float32_names_the_keypoint(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    doc = json.loads(f.read_text())
    doc["annotations"][2]["keypoints"][15] = 1e39
    f.write_text(json.dumps(doc))
    with pytest.raises(DataError, match=r"v.json: annotations\[2\]: keypoints\[15\] \(left_shoulder x\) is beyond "
                                        r"the float32 range .*: 1e\+39"):
        read_posetrack_file(f)


def test_npz_value_beyond_float32(tmp_path):
    g = np.zeros((3, 10, 16, 3))
    g[1, 6, 4, 1] = 1e39
    np.savez(tmp_path / "big.npz", gaits=g)
    with pytest.raises(DataError, match=r"big.npz: gaits\[1\]: .*frame 6, joint 4: 1e\+39 is beyond the float32"):
        read_npz(tmp_path / "big.npz")
    res = read_npz(tmp_path / "big.npz", on_error="skip")
    assert [r.key for r in res.records] == ["big/0", "big/2"] and [s.where for s in res.skipped] == ["gaits[1]"]


# --- symlinked folders ----------------------------------------------------------------------

def _symlink(link: Path, target: Path) -> None:
    try:
        link.symlink_to(target, target_is_directory=True)
    except (OSError, NotImplementedError) as e:  # e.g. Windows without the privilege
        pytest.skip(f"cannot create symlinks here: {e}")


def test_ntu_symlinked_skeleton_folder_is_read(tmp_path):
    real = ntu_folder(tmp_path / "elsewhere" / "nturgb+d_skeletons")
    (tmp_path / "data").mkdir()
    _symlink(tmp_path / "data" / "nturgb+d_skeletons", real)
    res = read_ntu_dir(tmp_path / "data", progress=False, workers=1)
    assert len(res.records) == 16 and res.skipped == []
    assert all(r.source.startswith(str(tmp_path / "data" / "nturgb+d_skeletons")) for r in res.records)


def test_symlink_loop_terminates_without_duplicates(tmp_path):
    sk = ntu_folder(tmp_path / "sk")
    _symlink(sk / "again", sk)                      # a link to itself ...
    (sk / "deeper").mkdir()
    _symlink(sk / "deeper" / "up", tmp_path)        # ... and to an ancestor
    _symlink(tmp_path / "twin", sk)                 # a second link to one folder: read once
    files = list_ntu_files(tmp_path)
    assert len(files) == 8 and len({f.name for f in files}) == 8
    assert len(read_ntu_dir(tmp_path, progress=False, workers=1).records) == 16


def test_dangling_links_are_counted_skips(tmp_path, caplog):
    sk = ntu_folder(tmp_path / "sk")
    (sk / "nturgb+d_skeletons").symlink_to(tmp_path / "unmounted_disk")
    (sk / "S009C001P001R001A059.skeleton").symlink_to(tmp_path / "gone.skeleton")
    res = read_ntu_dir(sk, progress=False, workers=1)
    assert len(res.records) == 16
    assert sorted((Path(s.path).name, s.where) for s in res.skipped) == [
        ("S009C001P001R001A059.skeleton", "symlink"), ("nturgb+d_skeletons", "symlink")]
    assert all("broken symbolic link" in s.reason for s in res.skipped)
    assert "broken symbolic link" in caplog.text
    # a folder holding nothing but a broken link says so instead of "found 0 files"
    lonely = tmp_path / "lonely"
    lonely.mkdir()
    (lonely / "nturgb+d_skeletons").symlink_to(tmp_path / "unmounted_disk")
    with pytest.raises(DataError, match="1 broken symbolic links"):
        read_ntu_dir(lonely, progress=False)


def test_posetrack_and_npz_follow_symlinked_folders(tmp_path):
    make_tree(tmp_path / "real", 2, 1)
    (tmp_path / "pt").mkdir()
    _symlink(tmp_path / "pt" / "annotations", tmp_path / "real" / "annotations")
    (tmp_path / "pt" / "stale").symlink_to(tmp_path / "missing.json")
    res = read_posetrack_dir(tmp_path / "pt", workers=1, progress=False)
    assert len(res.records) == len(read_posetrack_dir(tmp_path / "real", workers=1, progress=False).records) > 0
    assert [(Path(s.path).name, s.where) for s in res.skipped if s.where == "symlink"] == [("stale", "symlink")]
    assert len(read_posetrack_dir(tmp_path / "pt", split="train", workers=1, progress=False).records) > 0

    np.savez(tmp_path / "real" / "g.npz", gaits=np.zeros((2, 5, 16, 3)))
    (tmp_path / "n").mkdir()
    _symlink(tmp_path / "n" / "linked", tmp_path / "real")
    assert [r.key for r in read_npz_dir(tmp_path / "n").records] == ["g/0", "g/1"]


def test_ewalk_dangling_features_link_is_counted(tmp_path):
    good_pair(tmp_path)
    (tmp_path / "features_ELMD.h5").symlink_to(tmp_path / "nowhere.h5")
    res = read_ewalk_dir(tmp_path)
    assert len(res.records) == 2
    assert [(Path(s.path).name, s.where) for s in res.skipped] == [("features_ELMD.h5", "symlink")]


def test_list_files_unreadable_folder_is_a_skip(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root reads every folder")
    (tmp_path / "locked").mkdir()
    (tmp_path / "a.json").write_text("{}")
    os.chmod(tmp_path / "locked", 0)
    try:
        files, skipped = folder.list_files(tmp_path, lambda n: n.endswith(".json"))
    finally:
        os.chmod(tmp_path / "locked", 0o755)
    assert files == [tmp_path / "a.json"] and [(Path(s.path).name, s.where) for s in skipped] == [("locked", "folder")]


# --- the smaller holes --------------------------------------------------------------------

@pytest.mark.parametrize("value", [True, False])
def test_posetrack_rejects_json_bool_coordinates(tmp_path, value):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    doc = json.loads(f.read_text())
    doc["annotations"][5]["keypoints"][16] = value
    f.write_text(json.dumps(doc))
    with pytest.raises(DataError, match=rf"v.json: annotations\[5\]: keypoints\[16\] \(left_shoulder y\) is a JSON "
                                        rf"bool, expected a number: {value}"):
        read_posetrack_file(f)


def test_npz_rejects_complex_gaits_and_fps(tmp_path):
    np.savez(tmp_path / "c.npz", gaits=np.ones((1, 5, 16, 3)) * (1 + 2j))
    with pytest.raises(DataError, match=r"c.npz: gaits: .*complex128; coordinates must be real"):
        read_npz(tmp_path / "c.npz")
    np.savez(tmp_path / "f.npz", gaits=np.ones((1, 5, 16, 3)), fps=np.complex128(30 + 1j))
    with pytest.raises(DataError, match=r"f.npz: fps: expected a positive scalar"):
        read_npz(tmp_path / "f.npz")


@pytest.mark.parametrize("ids, problem", [
    (np.array(["a", "b", "a"]), r"duplicate track_id 'a' for gaits\[0\] and gaits\[2\]"),
    (np.array([7, 3, 7]), r"duplicate track_id '7' for gaits\[0\] and gaits\[2\]"),
    (np.array(["", "0", "x"]), r"gaits\[0\] and gaits\[1\] would both get key 'd/0'"),   # index 0 vs id "0"
])
def test_npz_duplicate_track_ids(tmp_path, ids, problem):
    np.savez(tmp_path / "d.npz", gaits=np.zeros((3, 5, 16, 3)), track_id=ids)
    for on_error in ("raise", "skip"):   # a file-level inconsistency: no record can be trusted to its key
        with pytest.raises(DataError, match=rf"d.npz: track_id: {problem}"):
            read_npz(tmp_path / "d.npz", on_error=on_error)


def _npz_with_member(path: Path, name: str, raw: bytes) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr(name, raw)
    return path


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, a, allow_pickle=True)
    return buf.getvalue()


def test_npz_truncated_array_is_named_truthfully(tmp_path):
    f = _npz_with_member(tmp_path / "t.npz", "gaits.npy", _npy(np.zeros((2, 5, 16, 3)))[:-100])
    with pytest.raises(DataError, match=r"t.npz: gaits: its header declares \(2, 5, 16, 3\) float64 \(3,840 bytes\) but the file holds 3,740: truncated") as e:
        read_npz(f)
    assert "pickle" not in str(e.value)
    # an object array is still told apart: it really needs pickle
    g = _npz_with_member(tmp_path / "o.npz", "track_id.npy", _npy(np.array([{"a": 1}], dtype=object)))
    with pytest.raises(DataError, match=r"o.npz: track_id: object array: cannot be loaded without pickle"):
        read_npz(g)
    res = read_npz_dir(tmp_path, on_error="skip")
    assert sorted((Path(s.path).name, s.where) for s in res.skipped) == [("o.npz", "file"), ("t.npz", "file")]

