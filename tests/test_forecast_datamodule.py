import json

import numpy as np
import pytest

from ewarenet.training.datamodules.forecast import ForecastDataModule, resample
from ewarenet.data.records import GaitRecord, ReadResult
from ewarenet.data.synthetic import synthetic_emotion_records


def _walks(n=24, frames=120, seed=0):
    return lambda: synthetic_emotion_records(n, seed, frames=frames, mode="walk", gaits_per_subject=2)


def test_windows_shapes_and_labels():
    dm = ForecastDataModule(_walks(), obs_frames=20, pred_frames=10, stride=15, seed=0)
    dm.setup()
    item = dm._data["train"][0]
    assert item["obs"].shape == (20, 16, 3) and item["future"].shape == (10, 16, 3)
    assert item["obs_mask"].shape == (20, 16) and bool(item["obs_mask"].all())
    assert 0 <= item["emotion"] < 4
    # 120 frames, span 30, stride 15 -> starts 0, 15, ..., 90: 7 windows per track
    assert len(dm._data["train"]) == 7 * dm.report["tracks_per_split"]["train"]
    assert dm.report["selected_on_reported_split"] is False and "held-out test" in dm.report["protocol_note"]
    # windows come in the tracks' own coordinates (the task applies the frame): a slice of the track
    k, start = dm._data["train"].windows[0]
    track = dm._data["train"].tracks[k]
    np.testing.assert_array_equal(item["obs"].numpy(), track[start:start + 20])
    np.testing.assert_array_equal(item["future"].numpy(), track[start + 20:start + 30])


def test_split_by_subject_never_shares_a_walk():
    dm = ForecastDataModule(_walks(n=40), obs_frames=20, pred_frames=10, stride=5, split_by="subject", seed=3)
    dm.setup()
    subjects = {s: {k for k in keys} for s, keys in dm.split_keys.items()}
    recs = {r.key: r.subject for r in _walks(n=40)().records}
    by = {s: {recs[k] for k in ks} for s, ks in subjects.items()}
    assert not (by["train"] & by["val"]) and not (by["train"] & by["test"]) and not (by["val"] & by["test"])
    # every window of a split comes from a track of that split
    for s, ds in dm._data.items():
        assert {dm.track_keys[k] for k in ds.windows[:, 0]} == set(dm.split_keys[s])


def test_split_and_stats_are_recorded(tmp_path):
    dm = ForecastDataModule(_walks(), obs_frames=20, pred_frames=10, seed=1)
    dm.setup()
    dm.write_split(tmp_path / "split.json")
    saved = json.loads((tmp_path / "split.json").read_text())
    assert saved["seed"] == 1 and set(saved["keys"]) == {"train", "val", "test"}
    assert np.array(saved["stats"]["position_std"]).shape == (16, 3)
    assert "train split" in saved["stats"]["computed_on"]


def test_stats_come_from_training_windows_only():
    def source():
        recs = []
        for i in range(30):
            g = np.zeros((40, 16, 3), np.float32) + (100.0 if i % 3 == 0 else 0.0)
            g += np.random.default_rng(i).normal(size=g.shape).astype(np.float32)
            recs.append(GaitRecord(key=f"t{i}", gait=g, subject=f"s{i}"))
        return ReadResult(recs)
    dm = ForecastDataModule(source, obs_frames=10, pred_frames=5, coords="global", seed=0)
    dm.setup()
    train_keys = dm.split_keys["train"]
    share = np.mean([int(k[1:]) % 3 == 0 for k in train_keys])
    assert np.mean(dm.stats["position_mean"]) == pytest.approx(100 * share, abs=1.0)


def test_resampling_to_the_stated_fps():
    g = np.arange(61, dtype=np.float32)[:, None, None] * np.ones((1, 16, 3), np.float32)   # 2 s at 30 fps
    m = np.ones((61, 16), bool)
    m[31, 3] = False
    r, rm = resample(g, m, 30.0, 15.0)
    assert r.shape[0] == 31 and r[1, 0, 0] == 2.0 and r[-1, 0, 0] == 60.0
    up, um = resample(g, m, 30.0, 60.0)
    assert up.shape[0] == 121 and up[1, 0, 0] == pytest.approx(0.5)
    assert not um[61, 3] and not um[63, 3] and um[61, 2]       # interpolated from frame 31 -> unobserved
    assert um[60, 3] and um[64, 3]                               # exactly on frames 30 and 32
    assert rm[:, 3].all()                # downsampling to 15 fps skips frame 31, the only unobserved one


def test_tracks_at_another_fps_are_resampled_into_windows():
    def source():
        g = np.cumsum(np.ones((100, 16, 3), np.float32), 0)
        return ReadResult([GaitRecord(key=f"a{i}", gait=g, fps=60.0, subject=f"s{i}") for i in range(10)])
    dm = ForecastDataModule(source, fps=30.0, obs_frames=10, pred_frames=10, stride=10, coords="global")
    dm.setup()
    x = dm._data["train"][0]["obs"].numpy()
    assert np.allclose(np.diff(x[:, 0, 0]), 2.0)         # 60 -> 30 fps: every other frame


def test_ntu_style_cross_subject_split():
    def source():
        g = np.zeros((50, 16, 3), np.float32)
        return ReadResult([GaitRecord(key=f"S001P{p:03d}_{i}", gait=g + i, subject=f"P{p:03d}", sequence=f"S001P{p:03d}_{i}")
                           for p in range(1, 11) for i in range(3)])
    dm = ForecastDataModule(source, obs_frames=10, pred_frames=10,
                            split={"train_subjects": ["P001", "P002", "P004", "P005", "P008", "P009"], "val": 0.2})
    dm.setup()
    test_subj = {k.split("_")[0][-4:] for k in dm.split_keys["test"]}
    assert test_subj == {"P003", "P006", "P007", "P010"}
    assert dm.split_keys["val"] and not set(dm.split_keys["val"]) & set(dm.split_keys["train"])


def test_too_short_tracks_are_a_clear_error():
    src = lambda: ReadResult([GaitRecord(key="a", gait=np.zeros((10, 16, 3), np.float32))])  # noqa: E731
    with pytest.raises(ValueError, match="no track has 60 frames"):
        ForecastDataModule(src).setup()


def test_mostly_unobserved_windows_are_dropped_and_counted():
    def source():
        recs = []
        for i in range(12):
            m = np.ones((60, 16), bool)
            if i % 2:
                m[:20] = False                     # first window's observed part unobserved
            recs.append(GaitRecord(key=f"k{i}", gait=np.zeros((60, 16, 2), np.float32), mask=m, subject=f"s{i}"))
        return ReadResult(recs)
    dm = ForecastDataModule(source, obs_frames=20, pred_frames=10, stride=10, coords="global")
    dm.setup()
    assert dm.channels == 2 and dm.report["windows_dropped_unobserved"] == 6   # start 0 of each odd track
