import numpy as np
import pytest

from ewarenet.data.formats.npz import read_npz, read_npz_dir, write_npz
from ewarenet.data.records import DataError, GaitRecord


def _write(path, **arrays):
    np.savez(path, **arrays)
    return path


def test_roundtrip_any_records(tmp_path):
    rng = np.random.default_rng(0)
    recs = [GaitRecord(key=f"k{i}", gait=rng.normal(size=(20 + 5 * i, 16, 2)).astype(np.float32),
                       mask=rng.random((20 + 5 * i, 16)) > 0.2, emotion=[-1, 2, 0][i], fps=25.0,
                       subject=f"p{i}", sequence="video7") for i in range(3)]
    path = write_npz(tmp_path / "out.npz", recs)
    back = read_npz(path).records
    assert [r.num_frames for r in back] == [20, 25, 30] and [r.emotion for r in back] == [-1, 2, 0]
    for a, b in zip(recs, back):
        np.testing.assert_array_equal(a.gait, b.gait)
        np.testing.assert_array_equal(a.mask, b.mask)
        assert b.fps == 25.0 and b.subject == a.subject and b.sequence == "video7" and b.key == f"out/{a.key}"


def test_minimal_file_and_folder(tmp_path):
    _write(tmp_path / "a.npz", gaits=np.zeros((2, 10, 16, 3)))
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub" / "b.npz", gaits=np.ones((1, 12, 16, 3)), fps=np.float64(50))
    res = read_npz_dir(tmp_path)
    assert [r.key for r in res.records] == ["a/0", "a/1", "b/0"]
    assert res.records[2].fps == 50.0 and res.records[0].fps == 30.0 and res.records[0].emotion == -1


@pytest.mark.parametrize("arrays, where", [
    ({"gaits": np.zeros((2, 10, 15, 3))}, "gaits"),
    ({"gaits": np.zeros((10, 16, 3))}, "gaits"),
    ({"poses": np.zeros((2, 10, 16, 3))}, "file"),
    ({"gaits": np.zeros((2, 10, 16, 3)), "mask": np.ones((2, 10, 16))}, "mask"),
    ({"gaits": np.zeros((2, 10, 16, 3)), "emotion": np.array([0, 7])}, "emotion[1]"),
    ({"gaits": np.zeros((2, 10, 16, 3)), "length": np.array([10, 11])}, "length[1]"),
    ({"gaits": np.zeros((2, 10, 16, 3)), "fps": np.float64(-1)}, "fps"),
])
def test_bad_arrays_name_file_and_place(tmp_path, arrays, where):
    path = _write(tmp_path / "bad.npz", **arrays)
    with pytest.raises(DataError) as e:
        read_npz(path)
    assert "bad.npz" in str(e.value) and e.value.where == where


def test_nan_is_an_error_unless_masked(tmp_path):
    g = np.zeros((3, 10, 16, 3))
    g[1, 4, 2, 0] = np.nan
    with pytest.raises(DataError, match=r"gaits\[1\].*frame 4, joint 2"):
        read_npz(_write(tmp_path / "nan.npz", gaits=g))
    mask = np.ones((3, 10, 16), bool)
    mask[1, 4, 2] = False
    rec = read_npz(_write(tmp_path / "ok.npz", gaits=g, mask=mask)).records[1]
    assert np.isfinite(rec.gait).all() and not rec.mask[4, 2]
    # skip mode keeps the good gaits next to the bad one
    res = read_npz(tmp_path / "nan.npz", on_error="skip")
    assert [r.key for r in res.records] == ["nan/0", "nan/2"] and res.skipped[0].where == "gaits[1]"


def test_not_an_npz_and_missing(tmp_path):
    (tmp_path / "x.npz").write_text("hello")
    with pytest.raises(DataError, match="x.npz.*not a readable"):
        read_npz(tmp_path / "x.npz")
    with pytest.raises(DataError, match="no .npz files"):
        read_npz_dir(_empty(tmp_path))
    with pytest.raises(DataError, match="no such file"):
        read_npz_dir(tmp_path / "nowhere")
    res = read_npz_dir(tmp_path, on_error="skip")
    assert res.records == [] and res.skipped[0].where == "file"


def _empty(tmp_path):
    d = tmp_path / "empty"
    d.mkdir()
    return d
