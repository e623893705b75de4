import numpy as np
import pytest

from ewarenet.datamodules.splits import resolve_fractions, split_groups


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
