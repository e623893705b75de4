"""The gait library an export ships for the navigation world's bodies: balanced, labelled synthetic
walkers at the artifact's fps, long enough for the body model to take a cycle from each; written by
the forecaster's export beside intent.pt (not in the artifacts' index) and by scripts/gait_library.py."""
import json

import numpy as np
import pytest

from ewarenet.contract import validate_index
from ewarenet.export.gait_library import FILE_NAME, SEED_OFFSET, write_gait_library
from ewarenet.navigation.body import load_library, read_gait_file


def test_the_library_holds_labelled_walkers_the_body_model_reads(tmp_path):
    path = write_gait_library(tmp_path / FILE_NAME, 25.0, seed=3, per_emotion=2, seconds=4.0)
    arrays = read_gait_file(path)
    assert arrays["fps"] == 25.0 and arrays["gaits"].shape == (8, 100, 16, 3)
    assert sorted(arrays["emotion"].tolist()) == [0, 0, 1, 1, 2, 2, 3, 3]
    lib = load_library(path)
    assert lib.cycles.shape[0] == 8 and ((lib.stride > 0.5) & (lib.stride < 2.5)).all()   # metres per cycle
    other = write_gait_library(tmp_path / "other.npz", 25.0, seed=4, per_emotion=2, seconds=4.0)
    assert not np.array_equal(read_gait_file(other)["gaits"], arrays["gaits"])             # seeded
    assert SEED_OFFSET != 0
    with pytest.raises(ValueError, match="need fps > 0"):
        write_gait_library(tmp_path / "x.npz", 0.0)


def test_the_script_takes_the_artifacts_fps_and_seed_from_the_index(tmp_path):
    from scripts.gait_library import main

    (tmp_path / "manifest.json").write_text(json.dumps({"intent.pt": {"fps": 20.0, "seed": 5}}))
    path = main(["--out", str(tmp_path / FILE_NAME), "--per-emotion", "1", "--seconds", "4"])
    arrays = read_gait_file(path)
    assert arrays["fps"] == 20.0 and arrays["gaits"].shape[:2] == (4, 80)
    want = read_gait_file(write_gait_library(tmp_path / "same.npz", 20.0, seed=5, per_emotion=1, seconds=4.0))
    np.testing.assert_array_equal(arrays["gaits"], want["gaits"])


def test_the_forecasters_export_writes_it_beside_intent_pt(tmp_path):
    from ewarenet.export.intent import export_forecaster
    from ewarenet.training.tasks.forecast import ForecastTask

    task = ForecastTask({"name": "zero_velocity"}, obs_frames=8, pred_frames=4)
    stats = {"position_mean": task.norm_mean.tolist(), "position_std": task.norm_std.tolist()}
    paths = export_forecaster(task.net, task.norm_mean, task.norm_std, tmp_path, emotion_source="none",
                              ecn_path=None, obs_frames=8, pred_frames=4, coords="last_frame", fps=30.0,
                              stats=stats, extra={"seed": 2}, onnx=False)
    assert paths["gait_library"] == tmp_path / FILE_NAME
    assert read_gait_file(paths["gait_library"])["fps"] == 30.0
    index = validate_index(json.loads((tmp_path / "manifest.json").read_text()))
    assert sorted(index) == ["forecaster.pt", "intent.pt"]                  # an index of artifacts only
