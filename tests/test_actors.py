"""EWalk / E-Gait keys -> the actor who walked them: the groups a subject split keeps together."""
from collections import Counter

import h5py
import hydra
import numpy as np
import pytest

from ewarenet.data.formats.actors import actor_from_key


@pytest.mark.parametrize("key, actor", [
    ("001_Angry_positions.csv", "ewalk:001"), ("021_Sad_positions.csv", "ewalk:021"),
    ("ale_walk_an_1_fin_positions.csv", "walk:ale"), ("vas_walk_sa_1_fin_positions.csv", "walk:vas"),
    ("S11_2_positions.csv", "h36m:s11"), ("02_01_positions.csv", "cmu:2"), ("105_32_positions.csv", "cmu:105"),
    ("features_ELMD/12_01_positions.csv", "cmu:12"),
    # nobody for sure: each its own group
    ("File14_positions.csv", "File14_positions.csv"), ("1_3_11_positions.csv", "1_3_11_positions.csv"),
    ("3_Scene_7_database_normed_positions.csv", "3_Scene_7_database_normed_positions.csv"),
    ("00003_Happy", "00003_Happy"), ("0001_Angry_positions.csv", "0001_Angry_positions.csv"),
])
def test_actor_from_key(key, actor):
    assert actor_from_key(key) == actor


def test_ewalk_keys_name_51_actors_with_4_gaits_each(shared_data):
    with h5py.File(shared_data / "ewalk" / "labels.h5", "r") as f:
        keys = sorted(f.keys())
    assert len(keys) == 342
    actors = {k: actor_from_key(k) for k in keys}
    per = Counter(a for a in actors.values() if a.split(":")[0] in ("ewalk", "walk"))
    assert len(per) == 51 and set(per.values()) == {4} and sum(per.values()) == 204
    # each of these actors walked the four emotions once (the emotion word in the key)
    for actor in per:
        words = sorted(k.split("_")[1 if actor.startswith("ewalk") else 2][:2].lower()
                       for k, a in actors.items() if a == actor)
        assert words == ["an", "ha", "ne", "sa"] or words == ["an", "ha", "nu", "sa"], (actor, words)
    other = Counter(a.split(":")[0] for a in actors.values() if ":" in a and a not in per)
    assert other == {"h36m": 14, "cmu": 49}
    assert len({a for a in actors.values() if a.startswith("h36m")}) == 7
    assert len({a for a in actors.values() if a.startswith("cmu")}) == 38
    alone = [k for k, a in actors.items() if a == k]
    assert len(alone) == 342 - 204 - 14 - 49 == 75
    assert len(set(actors.values())) == 51 + 7 + 38 + 75


def _write_ewalk(folder, keys):
    """A format-exact features.h5 + labels.h5 pair (root-centred random gaits, labels 0..3 cycled)."""
    folder.mkdir(parents=True, exist_ok=True)
    with h5py.File(folder / "features.h5", "w") as f, h5py.File(folder / "labels.h5", "w") as lab:
        for i, k in enumerate(keys):
            g = np.random.default_rng(i).normal(scale=0.1, size=(30, 16, 3))
            g[:, 0] = 0
            f[k] = g.reshape(30, 48)
            lab[k] = np.int32(i % 4)


@pytest.mark.parametrize("config", ["ewalk", "elmd"])
def test_shipped_ewalk_configs_split_by_actor(train_cfg, tmp_path, config):
    emotions = ("Angry", "Happy", "Neutral", "Sad")
    keys = [f"{a:03d}_{e}_positions.csv" for a in range(1, 16) for e in emotions]
    keys += [f"{n}_walk_{e}_1_fin_positions.csv" for n in ("ale", "bob", "cat", "dan", "eve")
             for e in ("an", "ha", "nu", "sa")]
    keys += [f"File{i}_positions.csv" for i in range(12)]
    folder = tmp_path / "data" / config
    _write_ewalk(folder, keys)
    if config == "elmd":
        (folder / "features.h5").rename(folder / "features_ELMD.h5")
        (folder / "labels.h5").rename(folder / "labels_ELMD.h5")
    dm = hydra.utils.instantiate(train_cfg([f"data={config}", f"paths.data_dir={tmp_path / 'data'}"]).data)
    dm.setup()
    assert dm.split_by == "subject" and dm.report["split_by"] == "subject"
    where = {}
    for split, ks in dm.split_keys.items():
        for k in ks:
            assert where.setdefault(actor_from_key(k), split) == split, (k, split)
    assert len(where) == 20 + 12 and sum(map(len, dm.split_keys.values())) == len(keys)
