"""The shipped data configs instantiate and read real files (and fail clearly when they are missing)."""
import hydra
import pytest

from ewarenet.data.records import DataError


def _datamodule(train_cfg, overrides):
    return hydra.utils.instantiate(train_cfg(overrides).data)


def test_ewalk_config_reads_the_real_samples(train_cfg, shared_data):
    dm = _datamodule(train_cfg, ["data=ewalk", f"paths.data_dir={shared_data}"])
    dm.setup()
    assert dm.report["read"]["records"] == 3 and sum(dm.report["gaits_per_split"].values()) == 3
    # 002_Sad (label 3), 004_Angry and 008_Happy (label 1): 3 -> neutral, 1 -> angry under the EWalk map
    counts = {e: sum(c[e] for c in dm.report["emotion_counts_per_split"].values()) for e in ("neutral", "angry")}
    assert counts == {"neutral": 1, "angry": 2}
    item = dm._data["train"][0]
    assert item["gait"].shape == (75, 16, 3)          # 26-32 frames looped to 75


def test_step_cvae_config_labels_by_key_and_counts_skips(train_cfg, shared_data):
    dm = _datamodule(train_cfg, ["data=step_cvae", f"paths.data_dir={shared_data}"])
    dm.setup()
    assert dm.report["read"]["records"] == 40 and dm.report["read"]["skipped"] == 20


def test_missing_data_folder_names_the_folder(train_cfg, tmp_path):
    dm = _datamodule(train_cfg, ["data=ewalk", f"paths.data_dir={tmp_path}/nowhere"])
    with pytest.raises(DataError, match="nowhere"):
        dm.setup()


def test_label_map_override_from_the_command_line(train_cfg, shared_data):
    dm = _datamodule(train_cfg, ["data=ewalk", f"paths.data_dir={shared_data}",
                                 "data.source.label_map=[angry,neutral,happy,sad]"])
    dm.setup()
    counts = {e: sum(c[e] for c in dm.report["emotion_counts_per_split"].values()) for e in ("sad", "neutral")}
    assert counts == {"sad": 1, "neutral": 2}
