"""train.py's config checks (ewarenet/training/checks.py): the data/model pairing message lists what conf/ ships."""
import textwrap

import pytest
from omegaconf import OmegaConf

from ewarenet.training.checks import check_pairing, options_by_kind, prepare
from tests.conftest import ROOT


def _options(group: str) -> list[str]:
    return sorted(p.stem for p in (ROOT / "conf" / group).glob("*.yaml"))


def test_the_shipped_options_by_kind_are_every_option():
    data, models = options_by_kind(ROOT / "conf", "data", "kind"), options_by_kind(ROOT / "conf", "model",
                                                                                    "datamodule_kind")
    assert sorted(data) == sorted(models) == ["emotion", "forecast"]
    assert sorted(sum(data.values(), [])) == _options("data")          # inherited targets (elmd, bases) too
    assert sorted(sum(models.values(), [])) == _options("model")
    assert {"synthetic", "synthetic_2d", "ewalk"} <= set(data["emotion"]) and "ecn_cpu" in models["emotion"]
    assert {"synthetic_walks", "posetrack"} <= set(data["forecast"]) and "transformer" in models["forecast"]


@pytest.mark.parametrize("overrides, wanted", [(["data=synthetic", "model=zero_velocity"], "forecast"),
                                               (["model=ecn_cpu"], "emotion")])
def test_a_mismatched_pairing_lists_every_shipped_option(overrides, wanted, train_cfg):
    with pytest.raises(ValueError, match=f"needs {wanted} data") as err:
        prepare(train_cfg(overrides))
    msg = str(err.value)
    for kind, models in options_by_kind(ROOT / "conf", "model", "datamodule_kind").items():
        data = options_by_kind(ROOT / "conf", "data", "kind")[kind]
        assert f"{kind} models ({', '.join(models)}) run on data={'|'.join(data)}" in msg, msg
    # options a hand-written list once left out
    assert "synthetic_2d" in msg and "transformer_nogate" in msg and "transformer_paper" in msg


def test_a_new_option_is_listed_without_touching_the_check(tmp_path):
    """One yaml in conf/data and one in conf/model (inheriting their _target_ through defaults) are
    named in the message: nothing lists options by hand."""
    for path, text in {
        "data/base/mine.yaml": "_target_: ewarenet.training.datamodules.forecast.ForecastDataModule\nname: ???\n",
        "data/my_walks.yaml": "defaults:\n  - base/mine@_here_\n  - _self_\nname: my_walks\n",
        "data/my_gaits.yaml": "_target_: ewarenet.training.datamodules.emotion.EmotionDataModule\n",
        "model/shared.yaml": "_target_: ewarenet.training.tasks.forecast.ForecastTask\n",
        "model/my_forecaster.yaml": "defaults:\n  - /model/shared\n  - _self_\n",
        "model/broken.yaml": "_target_: no_such_package.Task\n",
    }.items():
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text(textwrap.dedent(text))

    class Data:
        kind = "emotion"

    class Task:
        datamodule_kind = "forecast"

    cfg = OmegaConf.create({"choices": {"data": "my_gaits", "model": "my_forecaster"}})
    with pytest.raises(ValueError) as err:
        check_pairing(Data(), Task(), cfg, conf_dir=tmp_path)
    assert str(err.value) == ("data=my_gaits provides emotion data but model=my_forecaster needs forecast data. "
                              "forecast models (my_forecaster, shared) run on data=my_walks")
