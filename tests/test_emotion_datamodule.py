import json

import numpy as np
import pytest

from ewarenet.training.datamodules.emotion import EmotionDataModule
from ewarenet.models.embedding import view_group
from ewarenet.data.records import GaitRecord, ReadResult, Skip
from ewarenet.data.skeleton import body_heading


def _source(n=40, t=(20, 75), labelled=True, subjects=None):
    rng = np.random.default_rng(0)

    def make():
        recs = []
        for i in range(n):
            g = rng.normal(scale=0.01, size=(int(rng.integers(*t)), 16, 3)).astype(np.float32)
            g[:, 10] += [-0.2, 0, 0]; g[:, 13] += [0.2, 0, 0]     # hips: faces -z (heading 0)
            g[:, 4] += [-0.2, 0.5, 0]; g[:, 7] += [0.2, 0.5, 0]   # shoulders
            recs.append(GaitRecord(key=f"g{i:03d}", gait=g, emotion=i % 4 if labelled else -1,
                                   subject=f"s{i // subjects}" if subjects else ""))
        return ReadResult(recs, [Skip("x.h5", "bad", "NaN coordinates")])
    return make


def test_split_by_gait_before_rotation(tmp_path):
    dm = EmotionDataModule(_source(), seed=1, jitter_angles=False)
    dm.setup()
    keys = {s: set(k) for s, k in dm.split_keys.items()}
    assert not (keys["train"] & keys["val"]) and not (keys["train"] & keys["test"]) and not (keys["val"] & keys["test"])
    assert sum(len(k) for k in keys.values()) == 40
    # every gait appears once per view angle, all in its own split
    assert len(dm._data["train"]) == 4 * len(keys["train"])
    items = [dm._data["test"][i] for i in range(len(dm._data["test"]))]
    assert [it["group"] for it in items[:4]] == [0, 1, 2, 3]
    assert all(it["target"] == 4 * it["emotion"] + it["group"] for it in items)
    assert all(it["gait"].shape == (75, 16, 3) for it in items)
    dm.write_split(tmp_path / "split.json")
    saved = json.loads((tmp_path / "split.json").read_text())
    assert set(saved["keys"]["test"]) == keys["test"] and saved["read"]["skipped"] == 1


def test_rotated_views_face_their_group():
    dm = EmotionDataModule(_source(), seed=0, jitter_angles=True)
    dm.setup()
    for ds, jitter in ((dm._data["train"], True), (dm._data["val"], False)):
        assert ds.jitter is jitter
        for i in range(16):
            it = ds[i]
            heading = body_heading(it["gait"].numpy())                 # per frame
            off = (heading - it["angle"] + 180) % 360 - 180
            assert abs(off.mean()) < 2 and np.abs(off).max() < 8, (i, it["angle"])   # faces its view angle
            assert view_group(it["angle"]) == it["group"]
            if not jitter:
                assert it["angle"] in (30, 110, 200, 300)


def test_split_by_subject_keeps_subjects_together():
    dm = EmotionDataModule(_source(n=60, subjects=3), split_by="subject", seed=0)
    dm.setup()
    subj = {s: {f"s{int(k[1:]) // 3}" for k in ks} for s, ks in dm.split_keys.items()}
    assert not (subj["train"] & subj["test"]) and not (subj["train"] & subj["val"])


def test_paper_protocol_tests_on_validation():
    dm = EmotionDataModule(_source(), split="paper")
    dm.setup()
    assert dm.test_split == "val" and dm.report["gaits_per_split"]["test"] == 0
    assert dm.test_dataloader().dataset is dm.val_dataloader().dataset


def test_unlabelled_gaits_are_a_clear_error():
    with pytest.raises(ValueError, match="no emotion label"):
        EmotionDataModule(_source(labelled=False)).setup()


def test_empty_source_is_a_clear_error():
    with pytest.raises(ValueError, match="no gaits"):
        EmotionDataModule(lambda: ReadResult([], [Skip("a.h5", "k", "NaN")])).setup()


def test_2d_projection_is_the_rotated_view_on_the_image_plane():
    dm3 = EmotionDataModule(_source(), seed=0, jitter_angles=False)
    dm2 = EmotionDataModule(_source(), seed=0, jitter_angles=False, projection="2d")
    dm3.setup()
    dm2.setup()
    a, b = dm3._data["val"][1], dm2._data["val"][1]
    assert b["gait"].shape == (75, 16, 2) and dm2.channels == 2 and b["target"] == a["target"]
    np.testing.assert_allclose(b["gait"][..., 0], a["gait"][..., 0])
    np.testing.assert_allclose(b["gait"][..., 1], -a["gait"][..., 1])       # y down, as in images
    with pytest.raises(ValueError, match="projection"):
        EmotionDataModule(_source(), projection="3d")


@pytest.mark.parametrize("overrides, block", [([], "ecn"), (["data=synthetic", "model=ecn_cpu"], None),
                                              (["data=synthetic_2d", "model=ecn_cpu"], None)])
def test_shipped_synthetic_configs_keep_each_walker_in_one_split(train_cfg, overrides, block):
    import hydra

    cfg = train_cfg(overrides)
    dm = hydra.utils.instantiate(cfg.ecn.data if block else cfg.data)
    dm.setup()
    subject = {r.key: r.subject for r in dm.source().records}
    where = {}
    for split, keys in dm.split_keys.items():
        for k in keys:
            assert where.setdefault(subject[k], split) == split, f"walker {subject[k]} in {where[subject[k]]} and {split}"
    assert len(where) == 500                      # 2,000 gaits, 4 per walker
    assert dm.report["split_by"] == "subject"


# --- k-fold and the paper protocol ------------------------------------------------------------

def test_kfold_folds_test_every_subject_once_and_are_recorded():
    tested = []
    for fold in range(5):
        dm = EmotionDataModule(_source(n=120, subjects=4), split="kfold", fold=fold, seed=2)
        dm.setup()
        subj = {s: {int(k[1:]) // 4 for k in ks} for s, ks in dm.split_keys.items()}
        assert not (subj["train"] & subj["test"]) and not (subj["train"] & subj["val"]) and not (subj["val"] & subj["test"])
        assert dm.test_split == "test" and dm.report["fold"] == fold and dm.report["folds"] == 5
        assert dm.report["selected_on_reported_split"] is False
        tested += dm.split_keys["test"]
    assert sorted(tested) == [f"g{i:03d}" for i in range(120)]
    with pytest.raises(ValueError, match="only applies with split=kfold"):
        EmotionDataModule(_source(), fold=1)
    with pytest.raises(ValueError, match="fold must be in 0..4"):
        EmotionDataModule(_source(), split="kfold", fold=5)


def test_paper_protocol_is_labelled_selected_on_the_reported_split():
    paper, holdout = EmotionDataModule(_source(), split="paper"), EmotionDataModule(_source())
    paper.setup()
    holdout.setup()
    assert paper.report["selected_on_reported_split"] is True and "same" in paper.report["protocol_note"]
    assert holdout.report["selected_on_reported_split"] is False


# --- view groups at uniformly random headings ---------------------------------------------------

def test_reported_split_carries_views_at_uniform_random_headings():
    dm = EmotionDataModule(_source(n=400), seed=0, jitter_angles=False)
    dm.setup()
    ds = dm._data["test"]
    assert dm._data["train"].random_angles is None and dm._data["val"].random_angles is None
    angles = np.sort(ds.random_angles)
    assert len(angles) == len(ds) >= 160 and angles.min() >= 0 and angles.max() < 360
    # uniform on [0, 360): the empirical CDF stays close to the line (Kolmogorov-Smirnov, 1% level)
    ecdf_gap = np.abs(np.arange(1, len(angles) + 1) / len(angles) - angles / 360).max()
    assert ecdf_gap < 1.63 / np.sqrt(len(angles))
    # unlike ProxEmo's four angles (>= 20 degrees from a group boundary), many lie near a boundary
    near = np.minimum(angles % 90, 90 - angles % 90) < 20
    fixed = np.asarray(dm.view_angles)
    assert near.mean() > 0.3 and not (np.minimum(fixed % 90, 90 - fixed % 90) < 20).any()
    for i in range(0, len(ds), 37):
        it = ds[i]
        assert it["angle_random"] == ds.random_angles[i] and it["group_random"] == view_group(it["angle_random"])
        off = (body_heading(it["gait_random"].numpy()) - it["angle_random"] + 180) % 360 - 180
        assert abs(off.mean()) < 2                              # the walker faces the drawn heading
        assert it["angle"] in (30, 110, 200, 300)               # the fixed view is unchanged
    again = EmotionDataModule(_source(n=400), seed=0)
    again.setup()
    other = EmotionDataModule(_source(n=400), seed=1)
    other.setup()
    assert (again._data["test"].random_angles == ds.random_angles).all()        # seeded
    assert not np.allclose(other._data["test"].random_angles[:10], ds.random_angles[:10])


def test_view_accuracy_at_random_headings_is_logged_from_the_random_views():
    import lightning as L
    import torch

    from ewarenet.models.ecn import split_probabilities
    from ewarenet.training.tasks.emotion import EmotionTask

    dm = EmotionDataModule(_source(n=80), seed=0, batch_size=16)
    dm.setup()
    task = EmotionTask(net={"image_size": [32, 32], "channels": [4, 8, 4], "padding": 1, "head": "pooled"},
                       optim={"name": "adam", "lr": 1e-3})
    trainer = L.Trainer(accelerator="cpu", logger=False, enable_progress_bar=False, enable_model_summary=False,
                        enable_checkpointing=False)
    (res,) = trainer.test(task, datamodule=dm, verbose=False)
    (val,) = trainer.validate(task, datamodule=dm, verbose=False)
    assert "test/view_acc" in res and "val/view_acc_random" not in val    # only where the data carry them
    task.eval()
    hits = []
    with torch.no_grad():
        for b in dm.test_dataloader():
            hits.append(split_probabilities(task(b["gait_random"]))[1].argmax(1) == b["group_random"])
    assert res["test/view_acc_random"] == pytest.approx(float(torch.cat(hits).float().mean()), abs=1e-6)
