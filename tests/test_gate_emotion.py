"""The gate check's test-time emotion: a trained forecaster fed labels, an ECN, uniform or shuffled
emotion without retraining (``ForecastTask.use_emotion``, evaluate.py's ``emotion`` key)."""
import pytest
import torch
from omegaconf import OmegaConf

from ewarenet.data.skeleton import NUM_EMOTIONS, NUM_JOINTS
from ewarenet.training.tasks.forecast import TEST_EMOTIONS, ForecastTask

NET = {"name": "transformer", "d_model": 16, "heads": 2, "enc_layers": 1, "dec_layers": 1, "ff": 32}
N, T = 40, 10


def _task(**kw) -> ForecastTask:
    torch.manual_seed(0)
    task = ForecastTask(dict(NET), obs_frames=T, pred_frames=T, emotion_source="labels", **kw)
    torch.nn.init.normal_(task.net.gate.weight, std=1.0)       # a gate that reacts to emotion
    torch.nn.init.normal_(task.net.head.weight, std=0.1)
    return task


def _batch(seed: int = 0) -> dict:
    g = torch.Generator().manual_seed(seed)
    obs = torch.randn(N, T, NUM_JOINTS, 3, generator=g)
    return {"obs": obs, "obs_mask": torch.ones(N, T, NUM_JOINTS, dtype=torch.bool),
            "future": obs[:, -1:].repeat(1, T, 1, 1) + 0.1,
            "future_mask": torch.ones(N, T, NUM_JOINTS, dtype=torch.bool),
            "emotion": torch.arange(N) % NUM_EMOTIONS}


def _gate_inputs(task, batch) -> torch.Tensor:
    """The emotion the network received in one evaluation pass."""
    seen = []
    hook = task.net.register_forward_pre_hook(lambda m, args: seen.append(args[2].clone()))
    with torch.no_grad():
        task.eval().predict_in_frame(batch)
    hook.remove()
    return seen[0]


def test_uniform_and_shuffled_change_what_the_gate_receives():
    task, batch = _task(), _batch()
    labels = torch.nn.functional.one_hot(batch["emotion"], NUM_EMOTIONS).float()
    torch.testing.assert_close(_gate_inputs(task, batch), labels)          # the trained source by default
    task.use_emotion("uniform")
    torch.testing.assert_close(_gate_inputs(task, batch), torch.full((N, NUM_EMOTIONS), 0.25))
    task.use_emotion("shuffled", seed=3)
    shuffled = _gate_inputs(task, batch)
    assert set(shuffled.sum(1).tolist()) == {1.0} and set(shuffled.flatten().tolist()) == {0.0, 1.0}
    torch.testing.assert_close(shuffled.sum(0), labels.sum(0))              # the label counts are kept
    assert (shuffled != labels).any(1).float().mean() > 0.5                 # the pairing is broken
    task.use_emotion("shuffled", seed=3)
    torch.testing.assert_close(_gate_inputs(task, batch), shuffled)         # seeded: the same pairing again
    task.use_emotion("shuffled", seed=4)
    assert not torch.equal(_gate_inputs(task, batch), shuffled)
    task.use_emotion(None)
    torch.testing.assert_close(_gate_inputs(task, batch), labels)


def test_the_forecast_follows_the_test_time_emotion():
    task, batch = _task(), _batch()
    preds = {}
    for source in ("labels", "uniform", "shuffled"):
        task.use_emotion(source)
        with torch.no_grad():
            preds[source] = task.predict_in_frame(batch)[0]
    assert (preds["labels"] - preds["uniform"]).abs().max() > 1e-3
    assert (preds["labels"] - preds["shuffled"]).abs().max() > 1e-3


def test_unlabelled_windows_stay_uniform_when_shuffled():
    task, batch = _task(), _batch()
    batch["emotion"][:10] = -1
    task.use_emotion("shuffled", seed=1)
    e = _gate_inputs(task, batch)
    assert (e == 0.25).all(1).sum() == 10 and (e.max(1).values == 1).sum() == N - 10


class _FixedECN(torch.nn.Module):
    """An ``ecn.pt`` stand-in: the same emotion for every gait."""

    def forward(self, gaits: torch.Tensor):
        n = gaits.shape[0]
        return torch.tensor([0.1, 0.2, 0.3, 0.4]).expand(n, 4), torch.full((n, 4), 0.25)


def test_ecn_emotion_from_a_given_path(tmp_path):
    path = tmp_path / "ecn.pt"
    torch.jit.script(_FixedECN()).save(str(path))
    task, batch = _task(), _batch()
    with pytest.raises(ValueError, match="needs ecn_path"):
        task.use_emotion("ecn")                         # neither the task nor the call has one
    with pytest.raises(FileNotFoundError, match="nowhere.pt"):
        task.use_emotion("ecn", str(tmp_path / "nowhere.pt"))
    task.use_emotion("ecn", str(path))
    torch.testing.assert_close(_gate_inputs(task, batch), torch.tensor([[0.1, 0.2, 0.3, 0.4]]).expand(N, 4))
    own = _task(ecn_path=str(path))                     # labels-trained with an ecn_path of its own
    own.use_emotion("ecn")
    torch.testing.assert_close(_gate_inputs(own, batch)[:, 3], torch.full((N,), 0.4))
    with pytest.raises(ValueError, match="must be one of"):
        task.use_emotion("random")


def test_training_ignores_the_test_time_emotion(monkeypatch):
    task, batch = _task(), _batch()
    monkeypatch.setattr(task, "log", lambda *a, **k: None)
    losses = []
    for source in (None, "shuffled"):
        task.use_emotion(source)
        torch.manual_seed(1)                            # the same dropout draws
        losses.append(task.train().training_step(batch, 0))
    assert torch.equal(losses[0], losses[1])


def test_evaluate_lists_emotions_only_for_forecasters_trained_with_one(tmp_path):
    from ewarenet.training.evaluation.runs import emotions_to_test

    for name, source in (("gated", "labels"), ("plain", "none")):
        (tmp_path / name).mkdir()
        OmegaConf.save({"model": {"emotion_source": source}}, tmp_path / name / "config.yaml")
    every = OmegaConf.create({"emotion": list(TEST_EMOTIONS)})
    assert emotions_to_test(every, tmp_path / "gated") == list(TEST_EMOTIONS)
    assert emotions_to_test(every, tmp_path / "plain") == [None]
    assert emotions_to_test(OmegaConf.create({"emotion": None}), tmp_path / "gated") == [None]
    assert emotions_to_test(OmegaConf.create({"emotion": "shuffled"}), tmp_path / "gated") == ["shuffled"]
    with pytest.raises(ValueError, match="'random'"):
        emotions_to_test(OmegaConf.create({"emotion": ["labels", "random"]}), tmp_path / "gated")


@pytest.mark.slow
def test_evaluate_writes_one_row_per_emotion(train_cfg, tmp_path):
    """A labels-trained gate evaluated with its own emotion and with each test-time one: 'labels' repeats
    the default evaluation exactly; the rows are apart in the table."""
    from evaluate import evaluate
    from train import train

    common = ["data=synthetic_walks", "data.source.n=40", "data.source.frames=80", "data.stride=20",
              "trainer.max_epochs=1", "trainer.enable_progress_bar=false", "export=false", "logger=none"]
    train(train_cfg([*common, "model=transformer", "model.emotion_source=labels"], name="t/gated"))
    train(train_cfg([*common, "model=transformer_nogate"], name="t/plain"))
    base = {"runs": [str(tmp_path / "t")], "checkpoint": "best", "split": "test", "batch_size": 64}
    own = evaluate(OmegaConf.create({**base, "out_dir": str(tmp_path / "e0")}))
    table = evaluate(OmegaConf.create({**base, "out_dir": str(tmp_path / "e1"),
                                       "emotion": ["labels", "uniform", "shuffled"]}))
    assert sorted(table["model"]) == ["transformer (emotion: labels)", "transformer (emotion: shuffled)",
                                      "transformer (emotion: uniform)", "transformer_nogate"]
    by = table.set_index("model")["mpjpe_mean"]
    assert by["transformer (emotion: labels)"] == own.set_index("model")["mpjpe_mean"]["transformer"]
    assert by["transformer_nogate"] == own.set_index("model")["mpjpe_mean"]["transformer_nogate"]
    assert "| transformer (emotion: uniform) |" in (tmp_path / "e1" / "table.md").read_text()
