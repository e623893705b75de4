"""One forecasting frame (``ewarenet.models.frame``) for training and export: every ``coords``, with masked
joints and hidden roots, eager vs scripted vs the training path (the task on a batch, the
datamodule's statistics) vs the exported ``intent.pt``; and the definition the datamodule had
before (``_reference_transform``, its numpy code) as the oracle, so training computes what it did."""
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from ewarenet.training.datamodules.forecast import ForecastDataModule
from ewarenet.export.artifacts import IntentArtifact
from ewarenet.export.emotion import export_emotion_net
from ewarenet.export.intent import export_intent
from ewarenet.export.torchscript import load_artifact
from ewarenet.models.frame import COORDS, ForecastFrame
from ewarenet.models.ecn import ECNConfig, EmotionNet
from ewarenet.data.records import GaitRecord, ReadResult
from ewarenet.training.tasks.forecast import ForecastTask

T_OBS, T_PRED = 8, 4


def _reference_transform(window, coords, obs_frames, mask):
    """The datamodule's numpy frame before the frame module (kept here as the oracle)."""
    seen = np.flatnonzero(mask[:obs_frames, 0])
    last = window[seen[-1], 0] if len(seen) else window[obs_frames - 1, 0]
    if coords == "global":
        return window.astype(np.float32, copy=True)
    if coords == "last_frame":
        return (window - last).astype(np.float32)
    root = np.where(mask[:, :1, None], window[:, :1], last) if not mask[:, 0].all() else window[:, :1]
    return (window - root).astype(np.float32)


def _windows(n=6, seed=0):
    """Global windows far from the origin with masked joints and hidden roots (the root is seen at
    least once in every observed part, as the datamodule guarantees); unobserved joints hold garbage."""
    rng = np.random.default_rng(seed)
    g = (rng.normal(size=(n, T_OBS + T_PRED, 16, 3)) + rng.normal(size=(n, 1, 1, 3)) * 50).astype(np.float32)
    m = rng.random(g.shape[:3]) < 0.8
    m[:, T_OBS - 3:T_OBS, 0] = False                  # root hidden in the last observed frames
    m[:, 1, 0] = True
    m[0, :, 5] = False                                # a joint never observed
    m[1, T_OBS:, 0] = False                           # root hidden in the whole future
    g[~m] = rng.normal(size=(int((~m).sum()), 3)).astype(np.float32) * 1e3
    return g, m


def _batch(g, m):
    t = torch.from_numpy
    return {"obs": t(g[:, :T_OBS]), "future": t(g[:, T_OBS:]), "obs_mask": t(m[:, :T_OBS]),
            "future_mask": t(m[:, T_OBS:]), "emotion": torch.arange(len(g)) % 4}


@pytest.mark.parametrize("coords", COORDS)
def test_frame_coordinates_are_the_datamodules_former_ones(coords):
    """Observed joints and the whole future, bit for bit (masked joints: the networks never read them)."""
    g, m = _windows()
    frame = ForecastFrame.identity(coords, 16, 3)
    b = _batch(g, m)
    obs, origin = frame.relative(b["obs"], b["obs_mask"])
    future = frame.future_relative(b["future"], b["future_mask"], origin)
    want = np.stack([_reference_transform(w, coords, T_OBS, k) for w, k in zip(g, m)])
    np.testing.assert_array_equal(np.where(m[:, :T_OBS, :, None], obs.numpy(), 0),
                                  np.where(m[:, :T_OBS, :, None], want[:, :T_OBS], 0))
    np.testing.assert_array_equal(future.numpy(), want[:, T_OBS:])
    assert not np.isnan(obs.numpy()).any()


@pytest.mark.parametrize("coords", COORDS)
@pytest.mark.parametrize("dtype", [torch.float32, torch.float64])
def test_scripted_frame_equals_eager(coords, dtype):
    g, m = _windows(seed=1)
    rng = np.random.default_rng(1)
    eager = ForecastFrame(coords, torch.from_numpy(rng.normal(size=(16, 3))).float(),
                          torch.from_numpy(rng.random((16, 3)) + 0.5).float())
    scripted = torch.jit.script(eager)
    b = {k: v.to(dtype) if v.is_floating_point() else v for k, v in _batch(g, m).items()}
    y = torch.randn(len(g), T_PRED, 16, 3)
    for f in (eager, scripted):
        x, origin = f.encode(b["obs"], b["obs_mask"])
        assert x.dtype == torch.float32 and origin.dtype == dtype
    outs = []
    for f in (eager, scripted):
        x, origin = f.encode(b["obs"], b["obs_mask"])
        outs.append([x, origin, f.decode(y, origin), f.future_relative(b["future"], b["future_mask"], origin),
                     f.emotion_input(b["obs"], b["obs_mask"])])
    for a, s in zip(*outs):
        assert torch.equal(a, s)
    assert outs[0][2].dtype == dtype


def _source(coords_seed=0):
    def source():
        g, m = _windows(n=30, seed=coords_seed)
        g = np.concatenate([g, g[:, ::-1]], 1)      # 24-frame tracks
        m = np.concatenate([m, m[:, ::-1]], 1)
        m[:, :, 0] = m[:, :, 0] | (np.arange(24) % 5 == 0)
        return ReadResult([GaitRecord(key=f"t{i}", gait=np.ascontiguousarray(g[i]), mask=np.ascontiguousarray(m[i]),
                                      subject=f"s{i}") for i in range(len(g))])
    return source


@pytest.mark.parametrize("coords", COORDS)
def test_statistics_are_computed_in_the_frame_as_before(coords):
    dm = ForecastDataModule(_source(), obs_frames=T_OBS, pred_frames=T_PRED, stride=3, coords=coords,
                            min_observed=0.1)
    dm.setup()
    ds = dm._data["train"]
    pos, pm = [], []
    for i in range(len(ds)):                                            # the former per-window loop
        g, m = ds.window(i)
        pos.append(_reference_transform(g, coords, T_OBS, m)[:T_OBS])
        pm.append(m[:T_OBS])
    pos, pm = np.stack(pos), np.stack(pm)
    w = pm[..., None].astype(np.float64)
    cnt = np.maximum(w.sum((0, 1)), 1)
    mean = (pos * w).sum((0, 1)) / cnt
    std = np.sqrt((((pos - mean) ** 2) * w).sum((0, 1)) / cnt)
    np.testing.assert_array_equal(np.array(dm.stats["position_mean"]), mean.astype(np.float32))
    np.testing.assert_array_equal(np.array(dm.stats["position_std"]), np.maximum(std, 1e-6).astype(np.float32))


def _task(coords, **kw):
    torch.manual_seed(0)
    task = ForecastTask({"name": "transformer", "d_model": 16, "heads": 2, "enc_layers": 1, "dec_layers": 1,
                         "ff": 32}, obs_frames=T_OBS, pred_frames=T_PRED, coords=coords, **kw).eval()
    torch.nn.init.normal_(task.net.head.weight, std=0.05)          # not the zero head: a real forecast
    task.norm_mean.copy_(torch.randn(16, 3) * 0.1)
    task.norm_std.copy_(torch.rand(16, 3) + 0.5)
    return task


@pytest.fixture(scope="module")
def ecn_pt(tmp_path_factory):
    torch.manual_seed(0)
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled")).eval()
    out = tmp_path_factory.mktemp("ecn")
    return export_emotion_net(net, out, fps=30.0, onnx=False)


def _stats():
    return {"position_mean": torch.zeros(16, 3).tolist(), "position_std": torch.ones(16, 3).tolist()}


@pytest.mark.filterwarnings("ignore:You are trying to")
@pytest.mark.parametrize("coords", COORDS)
def test_training_path_equals_the_exported_intent(coords, ecn_pt, tmp_path):
    """The task on a batch (metrics in the frame; forward in the data's coordinates), the eager
    artifact and the exported intent.pt: one frame, one emotion input, the same forecast."""
    task = _task(coords, emotion_source="ecn", ecn_path=str(ecn_pt))
    g, m = _windows(seed=2)
    b = _batch(g, m)
    ecn, _ = load_artifact(ecn_pt)
    paths = export_intent(task.net, task.norm_mean, task.norm_std, 
                          obs_frames=task.hparams.obs_frames, pred_frames=task.hparams.pred_frames, out_dir=tmp_path, coords=coords, fps=30.0, stats=_stats(), emotion_net=ecn, onnx=False)
    intent_pt, _ = load_artifact(paths["intent"])
    eager = IntentArtifact(task.net, task.norm_mean, task.norm_std, obs_frames=T_OBS, channels=3, coords=coords,
                           emotion_net=ecn).eval()
    with torch.no_grad():
        e_task = task.emotion(b)                          # what the gate sees in training
        pred_frame, future_frame = task.predict_in_frame(b)
        fut_task = task(b["obs"], b["obs_mask"], e_task)
        e_pt, _, fut_pt = intent_pt(b["obs"], b["obs_mask"])
        e_eager, _, fut_eager = eager(b["obs"], b["obs_mask"])
        _, origin = task.frame.relative(b["obs"], b["obs_mask"])
    assert torch.equal(e_task, e_pt) and torch.equal(e_eager, e_pt)
    assert torch.equal(fut_task, fut_eager)
    assert float((fut_task - fut_pt).abs().max()) < 1e-5             # TorchScript may fuse differently
    assert torch.equal(pred_frame.to(origin.dtype) + origin, fut_task)
    want = np.stack([_reference_transform(w, coords, T_OBS, k) for w, k in zip(g, m)])[:, T_OBS:]
    np.testing.assert_array_equal(future_frame.numpy(), want)          # the metrics' and the loss's targets
    loss = task.training_step(b, 0)                                      # the teacher-forced path runs
    assert torch.isfinite(loss)


def test_a_task_refuses_data_in_another_frame():
    task = _task("root_relative")
    with pytest.raises(ValueError, match="trained in coords='root_relative', the data has coords='last_frame'"):
        task.use_coords("last_frame")
    with pytest.raises(ValueError, match="trained in coords='root_relative', not coords='global'"):
        task.export("unused", SimpleNamespace(coords="global", fps=30.0, stats=_stats()))
