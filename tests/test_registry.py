"""The forecaster registry: every shipped forecasting yaml names a registered model (and every
registered model has a yaml), bad names and keys are named, and a newcomer's forecaster - one model
(registered where it is written) and one yaml - trains and evaluates through ForecastTask."""
from typing import List, Optional, Tuple

import lightning as L
import pytest
import torch
from omegaconf import OmegaConf
from torch import nn

from ewarenet.models import registry
from ewarenet.models.masks import last_observed
from ewarenet.models.registry import build_forecaster, forecasting_models, register_forecaster
from ewarenet.training.tasks.forecast import ForecastTask
from tests.conftest import ROOT, compose_train

MODEL_YAMLS = sorted(p.stem for p in (ROOT / "conf" / "model").glob("*.yaml"))
FORECAST_TASK = "ewarenet.training.tasks.forecast.ForecastTask"


def _model_node(name: str):
    return OmegaConf.load(ROOT / "conf" / "model" / f"{name}.yaml")


def test_every_forecasting_yaml_names_a_registered_model_and_every_model_has_one(tmp_path):
    named = set()
    for name in MODEL_YAMLS:
        node = compose_train(tmp_path / name, [f"model={name}"]).model
        if node._target_ != FORECAST_TASK:
            continue
        assert "model" not in node, f"conf/model/{name}.yaml: the network's key is net, not model"
        assert node.net.name in forecasting_models(), name
        named.add(node.net.name)
    assert named == set(forecasting_models())


def test_the_bases_hold_the_shared_keys():
    """Every model yaml sets its network and what differs; the rest comes from conf/model/base."""
    from ewarenet.models.emotion_registry import emotion_models

    for name in MODEL_YAMLS:
        own = _model_node(name)
        if "net" not in own or "name" not in own.net:            # a variant of another yaml (transformer_nogate)
            continue
        if own.net.name in forecasting_models():
            assert own.defaults[0] in ("base/forecast@_here_", "base/trained@_here_"), name
            assert not {"_target_", "_convert_", "obs_frames", "pred_frames", "channels", "horizons"} & set(own), name
        else:                                                    # an emotion model
            assert own.defaults[0] == "base/emotion@_here_", name
            assert "_target_" not in own and own.net.name in emotion_models(), name


def test_unknown_names_and_keys_are_named():
    with pytest.raises(ValueError, match=r"net.name='nope' is not a registered forecasting model; registered: .*gru"):
        build_forecaster({"name": "nope"}, 30, 30, 3)
    with pytest.raises(ValueError, match=r"'gru' \(ewarenet.models.gru.GRUSeq2Seq\) takes no net.hiden; net may hold: "
                                         r"hidden, layers"):
        build_forecaster({"name": "gru", "hiden": 8}, 30, 30, 3)
    with pytest.raises(ValueError, match=r"'zero_velocity' .* takes no net.window; net may hold: nothing but name"):
        build_forecaster({"name": "zero_velocity", "window": 3}, 30, 30, 3)
    with pytest.raises(ValueError, match=r"takes no net.pred_frames.*are the task's"):
        build_forecaster({"name": "constant_velocity", "pred_frames": 3}, 30, 30, 3)
    assert build_forecaster({"name": "constant_velocity", "window": 3}, 30, 7, 3).window == 3


# --- a newcomer's forecaster ----------------------------------------------------------------------

class ToyOffsets(nn.Module):
    """The last observed pose plus one learned offset per future step and joint. Records whether
    it was training and the teacher signal it was given, to check what the task passes."""

    def __init__(self, pred_frames: int, channels: int):
        super().__init__()
        self.offsets = nn.Parameter(torch.zeros(pred_frames, 16, channels))
        self.calls: List[Tuple[bool, Optional[torch.Tensor]]] = []

    def forward(self, obs, mask, emotion, future=None):
        self.calls.append((self.training, None if future is None else future.detach().clone()))
        return last_observed(obs, mask)[:, None] + self.offsets


@pytest.fixture
def toy(monkeypatch):
    """``toy_offsets`` registered for this test only (the registry is restored afterwards)."""
    forecasting_models()                         # the package's own models, registered before the copy
    monkeypatch.setattr(registry, "_FORECASTERS", dict(registry._FORECASTERS))

    @register_forecaster("toy_offsets")
    def build(obs_frames: int, pred_frames: int, channels: int) -> ToyOffsets:
        return ToyOffsets(pred_frames, channels)

    return "toy_offsets"


def test_a_name_registered_twice_is_an_error(toy):
    with pytest.raises(ValueError, match="'toy_offsets' is registered twice"):
        register_forecaster(toy)(lambda obs_frames, pred_frames, channels: ToyOffsets(pred_frames, channels))
    assert toy in forecasting_models()           # what pairing checks list


@pytest.mark.filterwarnings("ignore:You are trying to `self.log\\(\\)`")      # training_step without a Trainer
def test_the_task_gives_every_forecaster_the_teacher_in_training_and_none_in_evaluation(toy):
    """No model-specific branch: the teacher is the normalised future, each unobserved future joint
    filled with its last observed (normalised) position."""
    g = torch.Generator().manual_seed(0)
    task = ForecastTask({"name": toy}, obs_frames=6, pred_frames=4, channels=3, emotion_source="none")
    task.norm_mean.copy_(torch.randn(16, 3, generator=g))
    task.norm_std.copy_(torch.rand(16, 3, generator=g) + 0.5)
    batch = {"obs": torch.randn(2, 6, 16, 3, generator=g), "future": torch.randn(2, 4, 16, 3, generator=g),
             "obs_mask": torch.rand(2, 6, 16, generator=g) > 0.3, "future_mask": torch.rand(2, 4, 16, generator=g) > 0.3,
             "emotion": torch.tensor([0, -1])}
    batch["obs_mask"][:, :, 0] = True
    task.train()
    task.training_step(batch, 0)
    training, teacher = task.net.calls[-1]
    obs, future, _ = task.in_frame(batch)          # the task's coordinate frame (ewarenet.models.frame)
    obs_n, fut_n = task.normalise(obs), task.normalise(future)
    anchor = last_observed(obs_n, batch["obs_mask"])[:, None].expand_as(fut_n)
    assert training and teacher is not None
    fm = batch["future_mask"]
    torch.testing.assert_close(teacher[fm], fut_n[fm])
    torch.testing.assert_close(teacher[~fm], anchor[~fm])
    task.eval()
    task(batch["obs"], batch["obs_mask"], task.emotion(batch))
    assert task.net.calls[-1] == (False, None)


def test_a_new_forecaster_is_one_model_and_one_yaml(toy, tmp_path):
    """The toy's yaml lives outside conf/ (on Hydra's search path, as a newcomer's conf/model/<name>.yaml
    would be in conf/): it composes from the base, trains a few steps, is tested, and reloads."""
    (tmp_path / "conf" / "model").mkdir(parents=True)
    (tmp_path / "conf" / "model" / f"{toy}.yaml").write_text(
        "defaults:\n  - base/trained@_here_\n  - _self_\nnet:\n  name: toy_offsets\nemotion_source: none\n")
    cfg = compose_train(tmp_path / "run", [f"hydra.searchpath=[file://{tmp_path / 'conf'}]", f"model={toy}",
                                           "data.source.n=16", "data.source.frames=70", "data.stride=20",
                                           "data.batch_size=8", "model.optim.lr=0.05"])
    assert cfg.model.horizons == [5, 10, 15, 30] and cfg.model.optim.name == "adamw"   # from the bases
    import hydra

    task, datamodule = hydra.utils.instantiate(cfg.model), hydra.utils.instantiate(cfg.data)
    assert isinstance(task.net, ToyOffsets) and task.trainable
    trainer = L.Trainer(max_steps=3, limit_val_batches=1, limit_test_batches=2, logger=False, enable_checkpointing=False,
                        enable_progress_bar=False, enable_model_summary=False, default_root_dir=str(tmp_path))
    trainer.fit(task, datamodule=datamodule)
    assert task.net.offsets.abs().sum() > 0                           # it trained
    assert any(training and future is not None for training, future in task.net.calls)
    (results,) = trainer.test(task, datamodule=datamodule)
    assert all(torch.isfinite(torch.tensor(results[k])) for k in ("test/mpjpe", "test/rr_mpjpe", "test/mpjpe@30"))
    trainer.save_checkpoint(tmp_path / "toy.ckpt")
    back = ForecastTask.load_from_checkpoint(tmp_path / "toy.ckpt", map_location="cpu")
    assert back.hparams.net == {"name": toy} and isinstance(back.net, ToyOffsets)
    torch.testing.assert_close(back.net.offsets, task.net.offsets)
