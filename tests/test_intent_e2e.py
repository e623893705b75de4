"""The intent pipeline end to end: ECN -> gated forecaster -> ecn.pt / forecaster.pt / intent.pt,
loaded in a clean process and compared with the eager models."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from ewarenet.training.tasks.forecast import ForecastTask

pytestmark = pytest.mark.slow

CLEAN = r"""
import json, sys, torch
files = {"manifest.json": ""}
intent = torch.jit.load(sys.argv[1] + "/intent.pt", _extra_files=files)
forecaster = torch.jit.load(sys.argv[1] + "/forecaster.pt")
case = torch.load(sys.argv[2])
out = {"imported": sorted({k.split(".")[0] for k in sys.modules} & {"lightning", "ewarenet", "hydra"}),
       "manifest": json.loads(files["manifest.json"]), "diffs": [], "errors": []}
for x, emo, fut in zip(case["inputs"], case["emotion"], case["future"]):
    e, v, y = intent(x)
    out["diffs"].append(max(float((e - emo).abs().max()), float((y - fut).abs().max()),
                            float((forecaster(x, e) - y).abs().max())))
for bad in (torch.randn(2, 7, 16, 3), torch.randn(2, 30, 15, 3)):
    try:
        intent(bad)
    except Exception as ex:
        out["errors"].append(str(ex).strip().splitlines()[-1])
x = case["inputs"][0].clone(); x[0, 3, 2, 1] = float("nan")
try:
    intent(x)
except Exception as ex:
    out["errors"].append(str(ex).strip().splitlines()[-1])
m = torch.ones(x.shape[:3], dtype=torch.bool); m[0, 3, 2] = False
m[0, :, 5] = False                                     # joint 5 never observed at all
x[0, :, 5] = float("nan")
y_nan = intent(x, m)
x0 = x.clone(); x0[0, 3, 2] = 123.0; x0[0, :, 5] = -40.0   # whatever sits in masked joints is ignored
y0 = intent(x0, m)
out["masked_ok"] = bool(torch.isfinite(y_nan[2]).all()) and all(bool(torch.equal(a, b)) for a, b in zip(y_nan, y0))
mr = torch.ones(x.shape[:3], dtype=torch.bool); mr[0, :, 0] = False
try:
    intent(x0, mr)
except Exception as ex:
    out["errors"].append(str(ex).strip().splitlines()[-1])
print(json.dumps(out))
"""


def test_intent_pipeline_roundtrip(train_cfg, tmp_path):
    from train import train

    cfg = train_cfg(["experiment=smoke_intent", "data.obs_frames=30", "data.pred_frames=20", "export_onnx=true"])
    metrics = train(cfg)
    run = Path(cfg.paths.output_dir)
    export = run / "export"
    index = json.loads((export / "manifest.json").read_text())
    from ewarenet.export.onnx import available

    onnx = ["ecn.onnx", "forecaster.onnx", "intent.onnx"] if available() and cfg.export_onnx else []
    assert sorted(index) == sorted(["ecn.pt", "forecaster.pt", "intent.pt"] + onnx)
    assert (export / "gait_library.npz").is_file()          # the navigation world's walkers (not an artifact)
    run_id = json.loads((run / "run.json").read_text())["run_id"]      # as README promises: every manifest
    assert index["intent.pt"]["run_id"] == index["forecaster.pt"]["run_id"] == run_id
    assert index["ecn.pt"]["run_id"] == json.loads((run / "ecn" / "run.json").read_text())["run_id"]   # stage 1's
    man = index["intent.pt"]
    assert man["T_obs"] == 30 and man["T_pred"] == 20 and man["C"] == 3 and man["fps"] == 30.0
    assert man["emotions"] == ["happy", "sad", "angry", "neutral"] and len(man["normalisation"]["position_std"]) == 16
    assert "test/emotion_acc" in metrics["emotion_stage"]["test"] and "test/mpjpe" in metrics["test"]

    # eager reference: the best forecaster checkpoint + the stage-1 ECN, in global coordinates
    task = ForecastTask.load_from_checkpoint(run / metrics["best_checkpoint"], map_location="cpu").eval()
    ecn = torch.jit.load(str(export / "ecn.pt"))
    g = torch.Generator().manual_seed(0)
    inputs = [torch.randn(1, 30, 16, 3, generator=g) + 5, torch.randn(6, 30, 16, 3, generator=g) - 2]
    emotions, futures = [], []
    with torch.no_grad():
        for x in inputs:
            e, _ = ecn(x)
            futures.append(task(x, torch.ones(x.shape[:3], dtype=torch.bool), e))     # the data's coordinates
            emotions.append(e)
    case = tmp_path / "case.pt"
    torch.save({"inputs": inputs, "emotion": emotions, "future": futures}, case)
    res = subprocess.run([sys.executable, "-c", CLEAN, str(export), str(case)], capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    assert out["imported"] == []
    assert max(out["diffs"]) < 1e-4
    assert "exactly T_obs = 30" in out["errors"][0] and "(N, T_obs, 16, 3)" in out["errors"][1]
    assert "NaN" in out["errors"][2] and out["masked_ok"] is True
    assert "root (joint 0) is unobserved" in out["errors"][3]


def test_2d_pipeline_with_projected_emotion_network(train_cfg, tmp_path):
    """2D gaits (as PoseTrack's): the emotion network trains on image-plane projections of the 3D
    emotion walkers, and intent.pt takes (N, T_obs, 16, 2)."""
    import numpy as np

    from ewarenet.data.formats.npz import write_npz
    from ewarenet.data.records import GaitRecord
    from ewarenet.data.synthetic import synthetic_emotion_records
    from train import train

    recs = synthetic_emotion_records(40, 1, frames=80, mode="walk").records
    flat = [GaitRecord(key=r.key, gait=np.ascontiguousarray(r.gait[..., :2] * np.array([1, -1], np.float32)) * 100,
                       subject=r.subject, fps=r.fps) for r in recs]            # "pixels", y down
    write_npz(tmp_path / "gaits2d.npz", flat)
    cfg = train_cfg(["experiment=smoke_intent", "data=npz", "~data.source.n", "~data.source.frames",
                     f"data.source.root={tmp_path / 'gaits2d.npz'}",
                     "data.channels=2", "data.obs_frames=30", "data.pred_frames=20", "data.stride=20",
                     "data@ecn.data=synthetic_2d"], name="run2d")
    train(cfg)
    export = Path(cfg.paths.output_dir) / "export"
    index = json.loads((export / "manifest.json").read_text())
    assert index["ecn.pt"]["C"] == 2 and index["intent.pt"]["C"] == 2
    intent = torch.jit.load(str(export / "intent.pt"))
    e, v, y = intent(torch.randn(3, 30, 16, 2) * 50)
    assert y.shape == (3, 20, 16, 2) and torch.allclose(e.sum(1), torch.ones(3))
    assert index["intent.pt"]["outputs"][0]["note"] is None        # a real emotion network, not uniform


def test_pipeline_resume_reuses_stage_1_and_refuses_a_changed_one(train_cfg):
    from train import train

    first = train(train_cfg(["experiment=smoke_intent", "trainer.max_epochs=1"], name="r"))
    assert first["started_at_epoch"] == 0
    second = train(train_cfg(["experiment=smoke_intent", "trainer.max_epochs=2", "resume=true"], name="r"))
    assert second["started_at_epoch"] == 1 and second["epochs_trained"] == 2
    assert second["emotion_stage"]["best_checkpoint"] == first["emotion_stage"]["best_checkpoint"]
    with pytest.raises(ValueError, match="another config"):
        train(train_cfg(["experiment=smoke_intent", "trainer.max_epochs=3", "resume=true", "ecn.max_epochs=2"],
                        name="r"))
    # the seed is not in the config hash, but a stage 1 trained with another seed is not this run's either
    with pytest.raises(ValueError, match="seed 0 \\(this run: 1\\)"):
        train(train_cfg(["experiment=smoke_intent", "trainer.max_epochs=3", "resume=true", "seed=1"], name="r"))
