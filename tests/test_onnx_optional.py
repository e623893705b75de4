"""The ONNX export is optional: without the extra, export writes the .pt alone and says so; and the
eager emotion network behind an ecn.pt (what intent.onnx needs) is found from its manifest."""
import json
import logging

import lightning
import numpy as np
import torch

import ewarenet.export.onnx as export_onnx
from ewarenet.export.emotion import export_emotion_net
from ewarenet.export.intent import export_intent
from ewarenet.export.torchscript import load_artifact
from ewarenet.training.tasks.emotion import EmotionTask
from ewarenet.training.tasks.forecast import ForecastTask

NET = {"image_size": [32, 32], "channels": [4, 8, 4], "padding": 1, "head": "pooled", "gait_length": 8}


def test_without_the_extra_only_the_pt_is_written_and_that_is_logged(tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(export_onnx, "available", lambda: False)
    task = ForecastTask({"name": "zero_velocity"}, obs_frames=8, pred_frames=4)
    stats = {"position_mean": task.norm_mean.tolist(), "position_std": task.norm_std.tolist()}
    with caplog.at_level(logging.INFO, logger="ewarenet.export.onnx"):
        paths = export_intent(task.net, task.norm_mean, task.norm_std, tmp_path, obs_frames=8, pred_frames=4,
                              coords="last_frame", fps=30.0, stats=stats, emotion_net=None)
        torch.manual_seed(0)
        export_emotion_net(EmotionTask(NET, {"name": "adam", "lr": 1e-3}).net, tmp_path, fps=30.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["SHA256SUMS", "ecn.pt", "forecaster.pt", "intent.pt", "manifest.json"]
    assert set(paths) == {"forecaster", "intent"}
    assert "not writing forecaster.onnx / intent.onnx: the onnx extra is not installed" in caplog.text
    assert "not writing ecn.onnx" in caplog.text


def test_the_eager_emotion_network_behind_an_ecn_pt(tmp_path):
    torch.manual_seed(0)
    task = EmotionTask(NET, {"name": "adam", "lr": 1e-3}).eval()
    (tmp_path / "checkpoints").mkdir()
    torch.save({"state_dict": task.state_dict(), "hyper_parameters": dict(task.hparams),
                "pytorch-lightning_version": lightning.__version__}, tmp_path / "checkpoints" / "best.ckpt")
    path = export_emotion_net(task.net, tmp_path / "export", fps=30.0, onnx=False,
                              extra={"source_checkpoint": "checkpoints/best.ckpt"})
    eager = export_onnx.eager_emotion_net(path)
    x = torch.from_numpy(np.random.default_rng(0).normal(size=(3, 8, 16, 3)))
    with torch.no_grad():
        assert all(torch.equal(a, b) for a, b in zip(eager(x), load_artifact(path)[0](x)))
    index = json.loads((tmp_path / "export" / "manifest.json").read_text())
    index["ecn.pt"]["source_checkpoint"] = "checkpoints/gone.ckpt"
    torch.jit.save(torch.jit.load(str(path)), str(path), _extra_files={"manifest.json": json.dumps(index["ecn.pt"])})
    assert export_onnx.eager_emotion_net(path) is None
