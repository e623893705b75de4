"""ewarenet.contract.load on artifacts written by the real export functions (tiny untrained
models, seconds): in process, in a clean interpreter without the training package, and ONNX."""
import json

import numpy as np
import pytest
import torch

from ewarenet import contract
from tests.test_contract import EXTRA, _stats, clean_run, imported

ALLOWED_TORCH = ("lightning", "pytorch_lightning", "hydra", "omegaconf", "torchmetrics", "ewarenet.models",
                 "ewarenet.training", "ewarenet.export", "ewarenet.data")   # forbidden even where torch is allowed


@pytest.fixture(scope="module")
def export_dir(tmp_path_factory):
    """ecn.pt, forecaster.pt and intent.pt as train.py writes them, from tiny untrained models."""
    from ewarenet.export.emotion import export_emotion_net
    from ewarenet.export.intent import export_intent
    from ewarenet.export.torchscript import load_artifact
    from ewarenet.models.ecn import ECNConfig, EmotionNet
    from ewarenet.training.tasks.forecast import ForecastTask

    torch.manual_seed(0)
    out = tmp_path_factory.mktemp("export")
    net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled")).eval()
    export_emotion_net(net, out, fps=30.0, extra=EXTRA, onnx=False)       # .onnx: tests/test_onnx_artifacts.py
    task = ForecastTask({"name": "transformer", "d_model": 8, "heads": 2, "enc_layers": 1, "dec_layers": 1,
                         "ff": 16}, obs_frames=8, pred_frames=4, channels=3).eval()
    task.norm_mean.copy_(torch.randn(16, 3) * 0.1)
    task.norm_std.copy_(torch.rand(16, 3) + 0.5)
    ecn, _ = load_artifact(out / "ecn.pt")
    export_intent(task.net, task.norm_mean, task.norm_std, out, obs_frames=8, pred_frames=4, coords="last_frame",
                  fps=30.0, stats=_stats(3), emotion_net=ecn, extra=EXTRA, onnx=False)
    return out


def _reference(export_dir, x, mask, emotion):
    """What the artifacts return when loaded the plain way (torch.jit.load)."""
    with torch.no_grad():
        ecn = torch.jit.load(str(export_dir / "ecn.pt"))(torch.from_numpy(x))
        intent = torch.jit.load(str(export_dir / "intent.pt"))(torch.from_numpy(x), torch.from_numpy(mask))
        future = torch.jit.load(str(export_dir / "forecaster.pt"))(torch.from_numpy(x), torch.from_numpy(emotion))
    return {"ecn": [t.numpy() for t in ecn], "intent": [t.numpy() for t in intent], "forecaster": [future.numpy()]}


def _inputs(n=3, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 8, 16, 3)).astype(np.float32)
    mask = rng.random((n, 8, 16)) < 0.9
    mask[:, :, 0] = True
    emotion = rng.dirichlet(np.ones(4), size=n).astype(np.float32)
    return x, mask, emotion


def test_load_runs_the_torchscript_artifacts(export_dir):
    index = contract.validate_index(json.loads((export_dir / "manifest.json").read_text()))
    x, mask, emotion = _inputs()
    ref = _reference(export_dir, x, mask, emotion)
    ecn, intent, fc = (contract.load(export_dir / f"{n}.pt") for n in ("ecn", "intent", "forecaster"))
    assert intent.manifest == index["intent.pt"] and ecn.manifest["artifact"] == "ecn"
    out = intent.predict(x, mask=mask)
    assert list(out) == ["emotion_probs", "view_group_probs", "future"] and out["future"].shape == (3, 4, 16, 3)
    for got, want in zip(intent(x, mask=mask.astype(np.int64)), ref["intent"]):   # mask cast to bool
        np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(ecn(x.astype(np.float64))[0], ref["ecn"][0])
    np.testing.assert_array_equal(fc.predict(gaits=x, emotion=emotion)["future"], ref["forecaster"][0])
    assert isinstance(out["future"], np.ndarray) and out["future"].dtype == np.float32
    # float64 world coordinates stay float64 through the artifact (its origin is subtracted in float64)
    far = x.astype(np.float64) + np.array([1e6, 0.0, -2e6])
    out64 = intent.predict(far, mask=mask)["future"]
    assert out64.dtype == np.float64
    np.testing.assert_allclose(out64 - np.array([1e6, 0.0, -2e6]), out["future"], atol=1e-3)


def test_load_names_the_file_and_the_input(export_dir, tmp_path):
    x, mask, emotion = _inputs()
    intent = contract.load(export_dir / "intent.pt")
    with pytest.raises(ValueError, match="intent.pt: input 'gaits' must have shape \\['N', 8, 16, 3\\].*got \\[3, 7"):
        intent(x[:, :7])
    with pytest.raises(ValueError, match="intent.pt: input 'mask' must have shape \\['N', 8, 16\\] \\(N = 3\\).*"
                                         "got \\[2, 8, 16\\]"):
        intent(x, mask=mask[:2])
    with pytest.raises(ValueError, match="intent.pt takes inputs \\['gaits', 'mask'\\].*unknown \\['emotion'\\]"):
        intent(x, emotion=emotion)
    with pytest.raises(ValueError, match="forecaster.pt takes inputs.*missing \\['emotion'\\]"):
        contract.load(export_dir / "forecaster.pt")(x)
    x[0, 2, 5, 1] = np.nan                          # the artifact's own check, as a ValueError
    with pytest.raises(ValueError, match="^intent.pt: gaits contain NaN or inf; pass a mask"):
        intent(x)
    assert np.isfinite(intent(x, mask=np.isfinite(x).all(-1))[2]).all()
    with pytest.raises(ValueError, match="intent.pt: the consumer needs T_obs = 30, the artifact has T_obs = 8"):
        contract.load(export_dir / "intent.pt", expect={"C": 3, "T_obs": 30})
    with pytest.raises(FileNotFoundError, match="no artifact at .*missing.pt"):
        contract.load(tmp_path / "missing.pt")
    (tmp_path / "model.tflite").write_text("")
    with pytest.raises(ValueError, match="unknown artifact type '.tflite'"):
        contract.load(tmp_path / "model.tflite")


def test_a_pt_without_or_with_a_newer_manifest_is_refused(export_dir, tmp_path):
    from ewarenet.contract.integrity import record       # each file pinned: what is tested is its manifest

    module = torch.jit.script(torch.nn.Identity())
    torch.jit.save(module, str(tmp_path / "bare.pt"))
    record(tmp_path / "bare.pt")
    with pytest.raises(ValueError, match="bare.pt: no manifest.json inside"):
        contract.load(tmp_path / "bare.pt")
    ecn_manifest = json.loads((export_dir / "manifest.json").read_text())["ecn.pt"]
    newer = {**ecn_manifest, "manifest_format": 2}
    torch.jit.save(module, str(tmp_path / "ecn.pt"), _extra_files={"manifest.json": json.dumps(newer)})
    record(tmp_path / "ecn.pt")
    with pytest.raises(ValueError, match="ecn.pt: manifest_format 2 is newer than this reader knows"):
        contract.load(tmp_path / "ecn.pt")
    one_output = torch.jit.script(OneOutput())      # the manifest promises emotion and view probabilities
    torch.jit.save(one_output, str(tmp_path / "ecn.pt"), _extra_files={"manifest.json": json.dumps(ecn_manifest)})
    record(tmp_path / "ecn.pt")
    with pytest.raises(ValueError, match="ecn.pt: returned 1 outputs, its manifest lists "
                                         "\\['emotion_probs', 'view_group_probs'\\]"):
        contract.load(tmp_path / "ecn.pt")(np.zeros((1, 5, 16, 3)))


class OneOutput(torch.nn.Module):
    def forward(self, gaits: torch.Tensor) -> torch.Tensor:
        return gaits.mean((1, 2, 3))


LOAD_CLEAN = r"""
import json, sys
import numpy as np
from ewarenet.contract import load
case = np.load(sys.argv[2])
out = {}
for name in ("ecn", "intent", "forecaster"):
    art = load(sys.argv[1] + "/" + name + ".pt", expect={"C": 3, "fps": 30.0})
    feed = {"ecn": {}, "intent": {"mask": case["mask"]}, "forecaster": {"emotion": case["emotion"]}}[name]
    out[name] = [a.tolist() for a in art(case["x"], **feed)]
out["modules"] = sorted(sys.modules)
print(json.dumps(out))
"""


@pytest.mark.slow
def test_load_in_a_clean_process_without_the_training_package(export_dir, tmp_path):
    x, mask, emotion = _inputs(5, seed=1)
    np.savez(tmp_path / "case.npz", x=x, mask=mask, emotion=emotion)
    out = clean_run(LOAD_CLEAN, export_dir, tmp_path / "case.npz", cwd=tmp_path)
    assert "torch" in out["modules"] and imported(out["modules"], ALLOWED_TORCH) == []
    for name, want in _reference(export_dir, x, mask, emotion).items():
        for got, w in zip(out[name], want):
            np.testing.assert_allclose(np.array(got, np.float32), w, rtol=0, atol=1e-6)  # through JSON


ONNX_CLEAN = r"""
import json, sys
import numpy as np
import onnx
from onnx import TensorProto, helper
# a stand-in forecaster.onnx: future = the last T_pred observed frames + 1 (no torch anywhere)
man = json.load(open(sys.argv[1]))
t_obs, t_pred = man["T_obs"], man["T_pred"]
const = lambda name, v: helper.make_tensor(name, TensorProto.INT64 if isinstance(v[0], int) else TensorProto.FLOAT,
                                           [len(v)], v)
graph = helper.make_graph(
    [helper.make_node("Slice", ["gaits", "starts", "ends", "axes"], ["last"]),
     helper.make_node("Add", ["last", "one"], ["future"])], "forecaster",
    [helper.make_tensor_value_info("gaits", TensorProto.FLOAT, ["N", t_obs, 16, 3]),
     helper.make_tensor_value_info("mask", TensorProto.BOOL, ["N", t_obs, 16]),
     helper.make_tensor_value_info("emotion", TensorProto.FLOAT, ["N", 4])],
    [helper.make_tensor_value_info("future", TensorProto.FLOAT, ["N", t_pred, 16, 3])],
    [const("starts", [t_obs - t_pred]), const("ends", [t_obs]), const("axes", [1]), const("one", [1.0])])
model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
model.ir_version = 8
helper.set_model_props(model, {"manifest.json": json.dumps(man)})
onnx.checker.check_model(model)
onnx.save(model, sys.argv[2])

from ewarenet.contract import load
art = load(sys.argv[2], expect={"T_obs": t_obs})
x = np.random.default_rng(0).normal(size=(2, t_obs, 16, 3))
out = {"manifest_ok": art.manifest == man, "torch": "torch" in sys.modules}
(future,) = art(x, mask=np.ones((2, t_obs, 16), bool), emotion=np.full((2, 4), 0.25))
out["max_diff"] = float(np.abs(future - (x[:, -t_pred:] + 1)).max())
(no_mask,) = art(x, emotion=np.full((2, 4), 0.25))     # an optional mask left out: all observed, as the .pt
out["no_mask_diff"] = float(np.abs(no_mask - future).max())
out["dtype"] = [str(future.dtype), str(art(x.astype(np.float32), emotion=np.full((2, 4), 0.25))[0].dtype)]
out["errors"] = []
for feed in ({"mask": np.ones((2, t_obs, 16), bool), "emotion": np.ones((3, 4))}, {"emotion": np.full((2, 4), 0.5)}):
    try:
        art(x, **feed)
    except ValueError as ex:
        out["errors"].append(str(ex))
print(json.dumps(out))
"""


def test_load_an_onnx_artifact_without_torch(tmp_path):
    pytest.importorskip("onnx")
    pytest.importorskip("onnxruntime")
    from tests.test_contract import real_manifests

    man = tmp_path / "manifest.json"
    man.write_text(json.dumps(real_manifests()["forecaster C=3 last_frame ecn=True"]))
    out = clean_run(ONNX_CLEAN, man, tmp_path / "forecaster.onnx", cwd=tmp_path)
    assert out["manifest_ok"] and not out["torch"] and out["max_diff"] < 1e-6 and out["no_mask_diff"] == 0
    assert out["dtype"] == ["float32", "float32"]     # cast to the stand-in's float32 graph, whose output it is
    assert "forecaster.onnx: input 'emotion' must have shape ['N', 4] (N = 2)" in out["errors"][0]
    assert "forecaster.onnx: emotion must hold probabilities" in out["errors"][1]     # the loader's check
