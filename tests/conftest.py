"""Shared test fixtures."""
from pathlib import Path

import pytest


@pytest.fixture
def shared_data() -> Path:
    """The real sample files (``../shared/data`` next to the project); skip where they are absent."""
    path = Path(__file__).resolve().parents[1].parent / "shared" / "data"
    if not path.is_dir():
        pytest.skip(f"real sample data not found at {path}")
    return path


ROOT = Path(__file__).resolve().parents[1]


def compose_train(run_dir: Path, overrides: list[str]):
    """Compose conf/train.yaml as ``python train.py <overrides>`` would, with its run directory at
    ``run_dir``; Hydra's runtime values (output dir, choices) resolve as in a real run. The .onnx
    exports (seconds each) are off unless an override asks for them (``export_onnx=true``)."""
    from hydra import compose, initialize_config_dir
    from hydra.core.hydra_config import HydraConfig
    from omegaconf import open_dict

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[f"hydra.run.dir={run_dir}", "export_onnx=false", *overrides], return_hydra_config=True)
    cfg.hydra.runtime.output_dir = str(run_dir)
    HydraConfig.instance().set_config(cfg)
    with open_dict(cfg):
        del cfg["hydra"]
    return cfg


@pytest.fixture
def train_cfg(tmp_path):
    """A factory: ``train_cfg(overrides, name="run")`` -> composed config writing under tmp_path."""
    def make(overrides=(), name="run"):
        return compose_train(tmp_path / name, list(overrides))
    return make
