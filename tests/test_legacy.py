"""Runs and configs written before the package's rooms: their old ``_target_``s are read under the
new names (with a warning naming both), a run's config hash did not change with the move, and an
old run directory evaluates to the same row as the run itself."""
import json
import logging
import shutil

import hydra
import pytest
from omegaconf import OmegaConf

from ewarenet.training import legacy
from ewarenet.training.legacy import MOVED, hash_form, new_target, upgrade_targets
from ewarenet.training.runs import config_hash
from tests.conftest import compose_train

SMOKE = ["experiment=smoke", "trainer.max_epochs=1", "export=false"]


# config_hash before the rooms (the code of 2026-12-24, computed from these overrides and paths.root_dir=.)
BEFORE_THE_MOVE = [([], "dc1a4c2e43"), (["model=ecn_cpu", "data=ewalk"], "483149e742"),
                   (["data=ntu", "model=gru"], "f38445c7b9"), (["trainer.enable_progress_bar=false"], "61088978a2")]


def old_config(cfg):
    """``cfg`` as it would have been written before the move (every target at its old place)."""
    return OmegaConf.create(legacy.hashed_targets(OmegaConf.to_container(cfg, resolve=False)))


def test_every_moved_module_is_importable_under_its_new_name():
    import importlib

    for old, new in MOVED.items():
        importlib.import_module(new)
        assert new_target(old + ".x") == new + ".x" and hash_form(new + ".x") == old + ".x"
    assert new_target("ewarenet.formatsx.y") == "ewarenet.formatsx.y"          # a prefix, not a match
    assert new_target("torch.optim.Adam") == "torch.optim.Adam"


def test_old_targets_are_read_under_their_new_names_with_a_warning(caplog):
    legacy._warned.clear()
    cfg = OmegaConf.create({"data": {"_target_": "ewarenet.datamodules.emotion.EmotionDataModule",
                                     "source": {"_target_": "ewarenet.formats.ewalk_h5.read_ewalk_dir", "root": "${x}"}},
                            "callbacks": [{"_target_": "ewarenet.callbacks.StampRun"}], "x": "data"})
    with caplog.at_level(logging.WARNING, logger="ewarenet.training.legacy"):
        upgrade_targets(cfg, "old/config.yaml")
    assert cfg.data._target_ == "ewarenet.training.datamodules.emotion.EmotionDataModule"
    assert cfg.data.source._target_ == "ewarenet.data.formats.ewalk_h5.read_ewalk_dir"
    assert cfg.callbacks[0]._target_ == "ewarenet.training.callbacks.StampRun"
    assert cfg.data.source.root == "data"                   # interpolations untouched
    for target in (cfg.data._target_, cfg.data.source._target_, cfg.callbacks[0]._target_):
        hydra.utils.get_object(target)
    assert ("old/config.yaml: data.source._target_: ewarenet.formats.ewalk_h5.read_ewalk_dir has moved to "
            "ewarenet.data.formats.ewalk_h5.read_ewalk_dir") in caplog.text


@pytest.mark.parametrize("overrides", [o for o, _ in BEFORE_THE_MOVE])
def test_the_config_hash_is_the_same_under_old_and_new_names(tmp_path, overrides):
    cfg = compose_train(tmp_path / "run", overrides)
    assert config_hash(cfg) == config_hash(old_config(cfg))


@pytest.mark.parametrize("overrides,before", BEFORE_THE_MOVE)
def test_config_hashes_did_not_change_with_the_move(tmp_path, overrides, before):
    # paths.root_dir pinned: a data root resolves through it, and train.py sets EWARENET_ROOT to the checkout
    assert config_hash(compose_train(tmp_path / "run", ["paths.root_dir=.", *overrides])) == before


@pytest.mark.slow
def test_an_old_run_directory_evaluates_as_the_run_itself(tmp_path):
    from evaluate import evaluate
    from train import train

    run = tmp_path / "run"
    train(compose_train(run, SMOKE))
    old = tmp_path / "old_run"
    shutil.copytree(run, old)
    saved = OmegaConf.load(old / "config.yaml")
    OmegaConf.save(old_config(saved), old / "config.yaml")
    assert "ewarenet.datamodules." in (old / "config.yaml").read_text()
    rows = {}
    for name, d in (("new", run), ("old", old)):
        table = evaluate(OmegaConf.create({"runs": [str(d)], "checkpoint": "best", "split": "test",
                                           "batch_size": 64, "out_dir": str(tmp_path / f"eval_{name}")}))
        rows[name] = table.drop(columns=["config_hash"]).to_dict("records")
        assert table["config_hash"].tolist() == [json.loads((d / "metrics.json").read_text())["config_hash"]]
    assert rows["old"] == rows["new"]
