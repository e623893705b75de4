"""The data options share their datamodule keys through conf/data/base/ (pulled in by `defaults`):
every option fills in what a base leaves open, and the bases are not options themselves."""
import pytest
from omegaconf import OmegaConf

from tests.conftest import ROOT

DATA = sorted(p.stem for p in (ROOT / "conf" / "data").glob("*.yaml"))
BASES = sorted(p.stem for p in (ROOT / "conf" / "data" / "base").glob("*.yaml"))


@pytest.mark.parametrize("data", DATA)
def test_every_data_option_fills_in_its_base(data, train_cfg):
    cfg = train_cfg([f"data={data}"])
    assert OmegaConf.missing_keys(cfg.data) == set(), data          # name and source: ??? in the base
    assert cfg.data.name == data and "_target_" in cfg.data.source


def test_the_bases_are_shared_and_not_options():
    assert BASES == ["emotion", "forecast"] and not set(BASES) & set(DATA)
    users = {b: [d for d in DATA if f"base/{b}@_here_" in (ROOT / "conf" / "data" / f"{d}.yaml").read_text()]
             for b in BASES}
    assert users == {"emotion": ["ewalk", "synthetic"], "forecast": ["npz", "ntu", "posetrack", "synthetic_walks"]}


@pytest.mark.parametrize("base", ["emotion", "forecast"])
def test_a_base_alone_does_not_instantiate(base, train_cfg):
    cfg = train_cfg([f"data=base/{base}"])
    with pytest.raises(Exception, match="name|source"):
        OmegaConf.to_container(cfg.data, throw_on_missing=True)
