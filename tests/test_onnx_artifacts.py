"""ecn.onnx / forecaster.onnx / intent.onnx (the onnx extra): the same pure-tensor cores as the .pt,
run by ONNX Runtime through ``ewarenet.contract.load`` (numpy checks from the manifest) - parity with
eager and TorchScript at two batch sizes for every coords, with masked joints and hidden roots; the
.pt's errors; and a clean process in which torch cannot be imported at all."""
import json
import re

import numpy as np
import pytest
import torch

pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")
pytest.importorskip("onnxscript")

from ewarenet import contract  # noqa: E402
from ewarenet.export.artifacts import EmotionArtifact  # noqa: E402
from ewarenet.export.emotion import export_emotion_net
from ewarenet.export.intent import export_intent
from ewarenet.models.frame import COORDS  # noqa: E402
from ewarenet.models.ecn import ECNConfig, EmotionNet  # noqa: E402
from ewarenet.training.tasks.forecast import ForecastTask  # noqa: E402
from tests.test_contract import clean_run  # noqa: E402

pytestmark = pytest.mark.slow      # exporting takes 5-20 s an artifact on 2 cores

T_OBS, T_PRED = 8, 4
TOL = 1e-5
DECODING = {"root_relative": "autoregressive"}        # the KV-cached decoder loop, unrolled in the graph


def _net():
    torch.manual_seed(0)
    return EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled",
                                gait_length=T_OBS)).eval()


@pytest.fixture(scope="module")
def exports(tmp_path_factory):
    """coords -> (export folder, eager task, eager ECN artifact), exported on first use."""
    made = {}

    def get(coords):
        if coords not in made:
            out = tmp_path_factory.mktemp(coords)
            torch.manual_seed(0)
            task = ForecastTask({"name": "transformer", "d_model": 16, "heads": 2, "enc_layers": 1, "dec_layers": 1,
                                 "ff": 32, "decoding": DECODING.get(coords, "parallel")}, obs_frames=T_OBS, pred_frames=T_PRED,
                                coords=coords).eval()
            torch.nn.init.normal_(task.net.head.weight, std=0.05)
            torch.nn.init.normal_(task.net.gate.weight, std=0.5)
            task.norm_mean.copy_(torch.randn(16, 3) * 0.1)
            task.norm_std.copy_(torch.rand(16, 3) + 0.5)
            ecn = EmotionArtifact(_net()).eval()
            stats = {"position_mean": task.norm_mean.tolist(), "position_std": task.norm_std.tolist()}
            paths = export_intent(task.net, task.norm_mean, task.norm_std, 
                          obs_frames=task.hparams.obs_frames, pred_frames=task.hparams.pred_frames, out_dir=out, coords=coords, fps=30.0, stats=stats, emotion_net=ecn)
            assert {"forecaster_onnx", "intent_onnx"} <= set(paths)
            made[coords] = out, task, ecn
        return made[coords]

    return get


def _case(n, seed=0, offset=100.0):
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, T_OBS, 16, 3)) + offset
    mask = rng.random((n, T_OBS, 16)) < 0.8
    mask[:, -3:, 0] = False                    # root hidden in the last frames
    mask[:, 0, 0] = True
    mask[0, :, 7] = False                      # a joint never seen
    x[~mask] = np.nan                          # unobserved joints may hold anything
    emotion = rng.dirichlet(np.ones(4), size=n).astype(np.float32)
    return x, mask, emotion


def _max_diff(a, b) -> float:
    return max(float(np.abs(np.asarray(u, np.float64) - np.asarray(v, np.float64)).max()) for u, v in zip(a, b))


@pytest.mark.parametrize("coords", COORDS)
@pytest.mark.parametrize("n", [1, 7])
def test_onnx_matches_eager_and_torchscript(exports, coords, n):
    out, task, ecn = exports(coords)
    x, mask, emotion = _case(n, seed=n)
    onnx_intent, pt_intent = contract.load(out / "intent.onnx"), contract.load(out / "intent.pt")
    onnx_fc, pt_fc = contract.load(out / "forecaster.onnx"), contract.load(out / "forecaster.pt")
    assert onnx_intent.manifest == pt_intent.manifest          # one contract for both runtimes
    with torch.no_grad():
        e, v = ecn.core(task.frame.emotion_input(torch.from_numpy(x), torch.from_numpy(mask)))
        eager = [e, v, task(torch.from_numpy(x), torch.from_numpy(mask), e)]
        eager_fc = task(torch.from_numpy(x), torch.from_numpy(mask), torch.from_numpy(emotion))
    for dtype in (np.float64, np.float32):
        got = onnx_intent(x.astype(dtype), mask=mask)
        assert got[2].dtype == dtype                           # the .pt's dtype contract
        assert _max_diff(got, pt_intent(x.astype(dtype), mask=mask)) <= TOL
        assert _max_diff(onnx_fc(x.astype(dtype), mask=mask, emotion=emotion),
                         pt_fc(x.astype(dtype), mask=mask, emotion=emotion)) <= TOL
    assert _max_diff(onnx_intent(x, mask=mask), [t.numpy() for t in eager]) <= TOL
    assert _max_diff(onnx_fc(x, mask=mask, emotion=emotion), [eager_fc.numpy()]) <= TOL


def test_ecn_onnx_matches_the_pt_at_two_batch_sizes(tmp_path):
    net = _net()
    export_emotion_net(net, tmp_path, fps=30.0)
    index = contract.validate_index(json.loads((tmp_path / "manifest.json").read_text()))
    assert index["ecn.onnx"]["inputs"]["gaits"]["shape"] == ["N", T_OBS, 16, 3]    # gait_length frames
    onnx_ecn, pt_ecn = contract.load(tmp_path / "ecn.onnx"), contract.load(tmp_path / "ecn.pt")
    for n in (1, 7):
        x = np.random.default_rng(n).normal(size=(n, T_OBS, 16, 3)) + 1e6       # float64 world coordinates
        assert _max_diff(onnx_ecn(x), pt_ecn(x)) <= TOL
        with torch.no_grad():
            assert _max_diff(onnx_ecn(x), [t.numpy() for t in EmotionArtifact(net)(torch.from_numpy(x))]) <= TOL
    with pytest.raises(ValueError, match="ecn.onnx: input 'gaits' must have shape \\['N', 8, 16, 3\\]"):
        onnx_ecn(np.zeros((2, 9, 16, 3)))
    bad = np.zeros((2, T_OBS, 16, 3))
    bad[1, 2, 3, 0] = np.inf
    with pytest.raises(ValueError, match="^ecn.onnx: gaits contain NaN or inf coordinates"):
        onnx_ecn(bad)


def _message(art, *args, **kw) -> str:
    with pytest.raises(ValueError) as err:
        art(*args, **kw)
    return str(err.value).split(": ", 1)[1]


def _words(message: str) -> str:
    """A message without its numbers (TorchScript prints floats with other digits than Python)."""
    return re.sub(r"\d[\d.e+-]*", "#", message)


def test_onnx_input_errors_are_the_pts(exports):
    """What a graph cannot check, the loader does from the manifest, with the .pt's message."""
    out, _, _ = exports("last_frame")
    arts = [(contract.load(out / f"intent.{s}"), contract.load(out / f"forecaster.{s}")) for s in ("onnx", "pt")]
    x, mask, emotion = _case(3)
    full = np.nan_to_num(x)
    no_root = mask.copy()
    no_root[1, :, 0] = False
    no_joint = mask.copy()
    no_joint[2] = False
    bad_emotion = emotion.copy()
    bad_emotion[0] = [0.5, 0.5, 0.5, -0.5]
    cases = [((x,), {}, "gaits contain NaN or inf; pass a mask"),
             ((x,), {"mask": np.ones_like(mask)}, "observed joints contain NaN or inf"),
             ((full,), {"mask": no_root}, "root \\(joint 0\\) is unobserved in every frame"),
             ((full,), {"mask": no_joint}, "no observed joint in any frame"),
             ((full.astype(np.float32) + 1e6,), {}, "float32 resolves coordinates only to .*pass float64 gaits"),
             ((full + 1e20,), {}, "float64 resolves coordinates only to .*subtract a local origin"),
             ((full[:, :7],), {}, "input 'gaits' must have shape \\['N', 8, 16, 3\\]")]
    for args, kw, pattern in cases:
        got = [_message(a[0], *args, **kw) for a in arts]
        assert _words(got[0]) == _words(got[1]), (pattern, got)
        assert re.search(pattern, got[0]), (pattern, got[0])
    got = [_message(a[1], full, emotion=bad_emotion) for a in arts]
    assert got[0] == got[1] and "emotion must hold probabilities" in got[0]
    # no mask = all observed (as the .pt), a NaN-free input runs
    np.testing.assert_allclose(arts[0][0](full)[2], arts[1][0](full)[2], atol=TOL)


ONNX_NO_TORCH = r"""
import json, sys
sys.modules["torch"] = None            # any "import torch" now fails: a machine without torch
import numpy as np
from ewarenet.contract import load
case = np.load(sys.argv[2])
out = {}
for name, feed in (("intent", {"mask": case["mask"]}), ("forecaster", {"mask": case["mask"], "emotion": case["emotion"]})):
    out[name] = [a.tolist() for a in load(sys.argv[1] + "/" + name + ".onnx", expect={"C": 3})(case["x"], **feed)]
out["modules"] = sorted(m for m in sys.modules if m.split(".")[0] in ("torch", "lightning", "hydra"))
print(json.dumps(out))
"""


def test_onnx_artifacts_load_where_torch_cannot_be_imported(exports, tmp_path):
    out, _, _ = exports("last_frame")
    x, mask, emotion = _case(4, seed=3)
    np.savez(tmp_path / "case.npz", x=x, mask=mask, emotion=emotion)
    got = clean_run(ONNX_NO_TORCH, out, tmp_path / "case.npz", cwd=tmp_path)
    assert got["modules"] == ["torch"]                  # only the blocked placeholder
    ref_intent = contract.load(out / "intent.pt")(x, mask=mask)
    ref_fc = contract.load(out / "forecaster.pt")(x, mask=mask, emotion=emotion)
    assert _max_diff(got["intent"], ref_intent) <= TOL and _max_diff(got["forecaster"], ref_fc) <= TOL


def test_a_torchscript_emotion_network_gives_forecaster_onnx_but_no_intent_onnx(tmp_path, caplog):
    """A loaded ecn.pt cannot be traced into intent.onnx: that is logged, not an error."""
    import logging

    from ewarenet.export.torchscript import load_artifact

    ecn_pt = export_emotion_net(_net(), tmp_path / "ecn", fps=30.0, onnx=False)
    task = ForecastTask({"name": "zero_velocity"}, obs_frames=T_OBS, pred_frames=T_PRED)
    stats = {"position_mean": task.norm_mean.tolist(), "position_std": task.norm_std.tolist()}
    with caplog.at_level(logging.INFO, logger="ewarenet.export.onnx"):
        paths = export_intent(task.net, task.norm_mean, task.norm_std, 
                          obs_frames=task.hparams.obs_frames, pred_frames=task.hparams.pred_frames, out_dir=tmp_path / "out", coords="last_frame", fps=30.0, stats=stats,
                              emotion_net=load_artifact(ecn_pt)[0])
    assert "forecaster_onnx" in paths and "intent_onnx" not in paths
    assert "not writing intent.onnx: its emotion network is TorchScript" in caplog.text
