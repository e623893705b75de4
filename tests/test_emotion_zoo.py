"""Every registered emotion model keeps the one interface: trains through EmotionTask, exports as
``ecn.pt`` (checked against the eager model), and that ``ecn.pt`` is the emotion network inside
``intent.pt``. A new model that lacks a tiny config in ``TINY`` fails here on purpose."""
import lightning as L
import pytest
import torch

from ewarenet.training.datamodules.emotion import EmotionDataModule
from ewarenet.export.intent import export_intent
from ewarenet.export.torchscript import load_artifact
from ewarenet.models.emotion_registry import build_emotion_model, emotion_config, emotion_models
from ewarenet.data.synthetic import synthetic_emotion_records
from ewarenet.training.tasks.emotion import EmotionTask
from ewarenet.training.tasks.forecast import ForecastTask

# the smallest useful configuration of each registered emotion model
TINY = {
    "ecn": {"name": "ecn", "image_size": [32, 32], "channels": [4, 8, 4], "padding": 1, "head": "pooled"},
    "affective": {"name": "affective", "hidden": [8]},
    "gait_heuristic": {"name": "gait_heuristic"},
    "stgcn": {"name": "stgcn", "channels": [8, 8], "strides": [1, 2]},
}
OPTIM = {"name": "adam", "lr": 1e-3}


def test_every_registered_emotion_model_has_a_tiny_config_here():
    assert "ecn" in emotion_models()
    assert sorted(TINY) == emotion_models()


def test_the_registry_names_what_a_model_does_not_take():
    with pytest.raises(ValueError, match=r"emotion model 'ecn' .* takes no net\.kernel; net may hold: name, gait_length"):
        emotion_config({**TINY["ecn"], "kernel": 3})
    with pytest.raises(ValueError, match=r"net.name='nope' is not a registered emotion model; registered: .*ecn"):
        build_emotion_model({"name": "nope"})


def test_a_config_without_a_name_is_an_ecn():
    """Checkpoints written before the registry carry no net.name."""
    net = {k: v for k, v in TINY["ecn"].items() if k != "name"}
    assert type(build_emotion_model(net)).__name__ == "EmotionNet"


def _datamodule():
    source = lambda: synthetic_emotion_records(n=32, seed=0, frames=40)   # noqa: E731
    dm = EmotionDataModule(source, name="tiny", gait_length=40, batch_size=32, seed=0)
    dm.setup()
    return dm


@pytest.fixture(scope="module")
def forecaster():
    torch.manual_seed(0)
    task = ForecastTask({"name": "transformer", "d_model": 16, "heads": 2, "enc_layers": 1, "dec_layers": 1,
                         "ff": 32}, obs_frames=12, pred_frames=6, emotion_source="ecn").eval()
    torch.nn.init.normal_(task.net.head.weight, std=0.05)
    return task


@pytest.mark.filterwarnings("ignore:.*(does not have many workers|configure_optimizers|You are trying to).*")
@pytest.mark.parametrize("name", sorted(TINY))
def test_each_emotion_model_trains_exports_and_serves_intent(name, forecaster, tmp_path):
    L.seed_everything(0)
    task = EmotionTask({**TINY[name], "gait_length": 40}, OPTIM)
    dm = _datamodule()
    trainer = L.Trainer(max_epochs=2, logger=False, enable_checkpointing=False, enable_progress_bar=False,
                        enable_model_summary=False, accelerator="cpu", num_sanity_val_steps=0)
    before = {k: v.clone() for k, v in task.state_dict().items()}
    trainer.fit(task, datamodule=dm)
    after = task.state_dict()
    assert any(not torch.equal(before[k], after[k]) for k in before), f"{name}: training changed nothing"
    if task.fitted_from_data:
        assert trainer.current_epoch == 1          # one fitting epoch, then stopped
    record = task.export(tmp_path / "export", dm, onnx=False)
    assert record["max_abs_diff_vs_eager"] < 1e-5
    ecn, manifest = load_artifact(record["path"])
    assert manifest["emotion_model"] == name and manifest["gait_length"] == 40

    gaits = torch.randn(3, 12, 16, 3, generator=torch.Generator().manual_seed(1)) * 0.3
    gaits[..., 0] += torch.linspace(0, 1, 12)[None, :, None]         # walking along x
    mask = torch.ones(3, 12, 16, dtype=torch.bool)
    paths = export_intent(forecaster.net, forecaster.norm_mean, forecaster.norm_std, out_dir=tmp_path / "intent",
                          obs_frames=12, pred_frames=6, coords="global", fps=30.0,
                          stats={"position_mean": [[0.0] * 3] * 16, "position_std": [[1.0] * 3] * 16},
                          emotion_net=ecn, onnx=False)
    intent, _ = load_artifact(paths["intent"])
    with torch.no_grad():
        emotion, view, future = intent(gaits, mask)
        want_emotion, want_view = ecn(forecaster.frame.emotion_input(gaits, mask))
    assert torch.allclose(emotion, want_emotion, atol=1e-6) and torch.allclose(view, want_view, atol=1e-6)
    assert torch.allclose(emotion.sum(1), torch.ones(3)) and future.shape == (3, 6, 16, 3)
