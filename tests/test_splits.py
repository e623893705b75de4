import numpy as np
import pytest

from ewarenet.training.datamodules.splits import kfold_split, resolve_fractions, split_groups, stratified_group_folds


def test_groups_never_straddle_splits_and_all_items_are_assigned():
    groups = [f"s{i % 37}" for i in range(500)]
    idx = split_groups(groups, resolve_fractions("holdout"), seed=3)
    all_idx = np.concatenate(list(idx.values()))
    assert sorted(all_idx.tolist()) == list(range(500))
    owner = {}
    for s, ii in idx.items():
        for i in ii:
            assert owner.setdefault(groups[i], s) == s


def test_split_is_seeded_and_order_independent():
    groups = [f"g{i}" for i in range(100)]
    a = split_groups(groups, resolve_fractions("holdout"), seed=1)
    b = split_groups(groups[::-1], resolve_fractions("holdout"), seed=1)
    c = split_groups(groups, resolve_fractions("holdout"), seed=2)
    assert {groups[i] for i in a["test"]} == {groups[::-1][i] for i in b["test"]}
    assert set(a["test"]) != set(c["test"])
    assert [len(a[s]) for s in ("train", "val", "test")] == [80, 10, 10]


def test_paper_protocol_has_no_test_split():
    idx = split_groups([str(i) for i in range(50)], resolve_fractions("paper"), seed=0)
    assert len(idx["test"]) == 0 and len(idx["val"]) == 5


@pytest.mark.parametrize("bad", [{"train": 0.5, "val": 0.2}, {"train": 0.9, "val": 0.0, "test": 0.1},
                                 {"train": 0.8, "val": 0.1, "tset": 0.1}, "random"])
def test_bad_fractions_are_rejected(bad):
    with pytest.raises(ValueError):
        resolve_fractions(bad)


def test_too_few_groups_is_an_error():
    with pytest.raises(ValueError, match="groups"):
        split_groups(["a", "b"], resolve_fractions("holdout"), seed=0)


# --- stratified group k-fold ------------------------------------------------------------------

def _grouped(n_groups=120, seed=0, p=(0.33, 0.1, 0.23, 0.34)):
    """Groups of 1-6 items with imbalanced labels (EWalk's label shares by default)."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 7, n_groups)
    groups = np.repeat([f"a{i}" for i in range(n_groups)], sizes)
    return groups, rng.choice(4, len(groups), p=p)


def _worst_share_gap(folds, labels, k):
    """Largest |label share in a fold - label share overall|, over folds and labels."""
    overall = np.bincount(labels, minlength=4) / len(labels)
    return max(np.abs(np.bincount(labels[folds == f], minlength=4) / np.sum(folds == f) - overall).max()
               for f in range(k))


def test_kfold_partitions_items_and_every_group_is_tested_once():
    groups, labels = _grouped()
    tested = []
    for fold in range(5):
        idx = kfold_split(groups, labels, 5, fold, seed=3)
        parts = [idx[s] for s in ("train", "val", "test")]
        assert all(len(p) for p in parts)
        assert sorted(np.concatenate(parts).tolist()) == list(range(len(groups)))     # a partition
        owner = {}
        for s, ii in idx.items():
            for g in groups[ii]:
                assert owner.setdefault(g, s) == s, (g, s)                            # groups stay whole
        tested += idx["test"].tolist()
        assert 0.07 < len(idx["val"]) / len(groups) < 0.13                           # about a tenth
    assert sorted(tested) == list(range(len(groups)))          # each item in exactly one test fold


def test_kfold_folds_are_stratified_by_label():
    groups, labels = _grouped(300)
    folds = stratified_group_folds(groups, labels, 5, seed=0)
    assert _worst_share_gap(folds, labels, 5) < 0.02
    sizes = np.bincount(folds)
    assert sizes.max() - sizes.min() <= 6                      # and about equal in size
    # a random assignment of the same groups is far less even: the criterion does the work
    uniq, gi = np.unique(groups, return_inverse=True)
    random = np.random.default_rng(0).integers(0, 5, len(uniq))[gi]
    assert _worst_share_gap(random, labels, 5) > 2 * _worst_share_gap(folds, labels, 5)


def test_kfold_is_seeded_and_order_independent():
    groups, labels = _grouped()
    a = stratified_group_folds(groups, labels, 5, seed=1)
    rev = stratified_group_folds(groups[::-1], labels[::-1], 5, seed=1)[::-1]
    assert (a == rev).all() and (a == stratified_group_folds(groups, labels, 5, seed=1)).all()
    assert (a != stratified_group_folds(groups, labels, 5, seed=2)).any()
    x, y = kfold_split(groups, labels, 5, 2, seed=1), kfold_split(groups, labels, 5, 2, seed=1)
    assert all((x[s] == y[s]).all() for s in x)


def test_kfold_fills_every_fold_and_rejects_bad_arguments():
    groups = np.array(["a", "b", "c", "d", "e", "f"])
    folds = stratified_group_folds(groups, [0, 0, 0, 0, 0, 1], 5, seed=0)
    assert sorted(set(folds.tolist())) == [0, 1, 2, 3, 4]
    with pytest.raises(ValueError, match="4 groups cannot fill 5 folds"):
        stratified_group_folds(["a", "b", "c", "d"], [0, 1, 0, 1], 5, seed=0)
    with pytest.raises(ValueError, match="fold must be"):
        kfold_split(groups, [0] * 6, 5, 5, seed=0)
    with pytest.raises(ValueError, match="kfold: emotion data only"):
        resolve_fractions("kfold")


def test_kfold_on_the_real_ewalk_labels_by_actor(shared_data):
    import h5py

    from ewarenet.data.formats.actors import actor_from_key

    with h5py.File(shared_data / "ewalk" / "labels.h5", "r") as f:
        keys = sorted(f.keys())
        labels = np.array([int(f[k][()]) for k in keys])
    actors = np.array([actor_from_key(k) for k in keys])
    folds = stratified_group_folds(actors, labels, 5, seed=0)
    assert all(len(set(folds[actors == a])) == 1 for a in set(actors))   # an actor's gaits share a fold
    assert _worst_share_gap(folds, labels, 5) < 0.03          # label shares within 3 points everywhere
    assert np.bincount(folds).min() >= 60                       # 342 / 5 = 68.4
