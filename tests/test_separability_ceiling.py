"""scripts/separability_ceiling.py measures the ceiling on the emotion network's own split."""
import importlib.util
import re

import hydra
import numpy as np
import pytest

from ewarenet.data.synthetic import STYLE_NAMES
from tests.conftest import ROOT
from tests.test_synthetic import _lda_accuracy

SMALL = ["ecn.data.source.n=400"]


def _script():
    spec = importlib.util.spec_from_file_location("separability_ceiling", ROOT / "scripts" / "separability_ceiling.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_ceiling_is_measured_on_the_emotion_stage_split(train_cfg, capsys):
    (run,) = _script().main([*SMALL, "seed=3"])
    printed = capsys.readouterr().out
    assert re.search(rf"separability ceiling: {100 * run['accuracy']:.1f} % \(seed 3;", printed)
    # the same split as the network's: the shipped emotion-stage data module, same overrides, same seed
    dm = hydra.utils.instantiate(train_cfg([*SMALL, "seed=3"]).ecn.data)
    dm.setup()
    assert run["test_keys"] == dm.split_keys["test"] and run["split_by"] == "subject" and run["test_walkers"] == 10
    # and an independent discriminant on that split agrees
    recs = dm.source().records
    x = np.array([[r.meta["style"][s] for s in STYLE_NAMES] for r in recs])
    y = np.array([r.emotion for r in recs])
    keys = np.array([r.key for r in recs])
    train = np.isin(keys, dm.split_keys["train"])
    test = np.isin(keys, dm.split_keys["test"])
    assert run["accuracy"] == pytest.approx(_lda_accuracy(x[train | test], y[train | test], train[train | test]))
    assert 0.5 < run["accuracy"] <= 1.0


def test_several_seeds_give_mean_and_spread(capsys):
    runs = _script().main([*SMALL, "--seeds", "0", "1"])
    assert [r["seed"] for r in runs] == [0, 1] and runs[0]["test_keys"] != runs[1]["test_keys"]
    assert "over seeds 0 1:" in capsys.readouterr().out


def test_data_without_true_style_is_a_clear_error(shared_data):
    with pytest.raises(ValueError, match="true style parameters"):
        _script().ceiling(["data@ecn.data=step_cvae", f"paths.data_dir={shared_data}"])
