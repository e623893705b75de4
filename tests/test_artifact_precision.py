"""intent.pt / forecaster.pt / ecn.pt with world coordinates far from the origin, absurd magnitudes
and non-finite values: float64 input keeps its precision, bad input and a bad result are errors
(raised inside TorchScript, so they reach the caller as ``torch.jit.Error``)."""
import numpy as np
import pytest
import torch
from torch import nn

from ewarenet.export.artifacts import EmotionArtifact, ForecasterArtifact, IntentArtifact
from ewarenet.models.ecn import ECNConfig, EmotionNet
from ewarenet.models.transformer import EmotionForecaster, ForecasterConfig
from ewarenet.data.synthetic import synthetic_emotion_records

T_OBS, T_PRED = 30, 10
# position_std of the synthetic walkers in last_frame coordinates is about 0.35 m (mean over joints)
NORM_STD = torch.full((16, 3), 0.35)


def _ecn() -> EmotionArtifact:
    torch.manual_seed(0)
    cfg = ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled", gait_length=75)
    return EmotionArtifact(EmotionNet(cfg)).eval().requires_grad_(False)


def _intent(coords: str, forecaster: nn.Module | None = None) -> IntentArtifact:
    torch.manual_seed(0)
    if forecaster is None:
        forecaster = EmotionForecaster(ForecasterConfig(obs_frames=T_OBS, pred_frames=T_PRED, d_model=16, heads=2,
                                                        enc_layers=1, dec_layers=1, ff=32))
        nn.init.normal_(forecaster.head.weight, std=0.05)    # the zero head would only copy the last pose
        nn.init.normal_(forecaster.gate.weight, std=0.5)     # and let the emotion make a difference
    return IntentArtifact(forecaster, torch.zeros(16, 3), NORM_STD, obs_frames=T_OBS, channels=3, coords=coords,
                          emotion_net=_ecn()).eval().requires_grad_(False)


@pytest.fixture(scope="module")
def scripted():
    """Scripted as export does: consumers run the TorchScript, so that is what is tested."""
    out = {}
    for coords in ("last_frame", "root_relative", "global"):
        intent = _intent(coords)
        out[coords] = (torch.jit.script(intent), torch.jit.script(ForecasterArtifact(intent)))
    return out


@pytest.fixture(scope="module")
def walk() -> torch.Tensor:
    """Two synthetic walkers near the world origin, float64 ``(2, T_OBS, 16, 3)``."""
    recs = synthetic_emotion_records(2, 0, frames=T_OBS, mode="walk").records
    return torch.from_numpy(np.stack([r.gait for r in recs])).double()


@pytest.mark.parametrize("coords", ["last_frame", "root_relative"])
@pytest.mark.parametrize("offset", [1e6, 1e7])
def test_world_offset_in_float64_changes_the_forecast_by_under_a_millimetre(scripted, walk, coords, offset):
    intent, forecaster = scripted[coords]
    shift = torch.tensor([offset, 0.0, -offset], dtype=torch.float64)
    e0, v0, y0 = intent(walk)
    e1, v1, y1 = intent(walk + shift)
    assert float((y1 - shift - y0).abs().max()) < 1e-3                   # metres
    assert y1.dtype == torch.float64                                     # output dtype = input dtype
    assert float((e1 - e0).abs().max()) < 1e-5 and float((v1 - v0).abs().max()) < 1e-5
    emotion = torch.tensor([[0.7, 0.1, 0.1, 0.1], [0.1, 0.1, 0.1, 0.7]])
    f0, f1 = forecaster(walk, emotion), forecaster(walk + shift, emotion)
    assert float((f1 - shift - f0).abs().max()) < 1e-3


def test_float32_input_keeps_float32_and_matches_float64_near_the_origin(scripted, walk):
    intent, _ = scripted["last_frame"]
    e32, _, y32 = intent(walk.float())
    e64, _, y64 = intent(walk)
    assert y32.dtype == torch.float32
    assert float((y32.double() - y64).abs().max()) < 1e-5 and float((e32 - e64).abs().max()) < 1e-5


def test_ecn_artifact_is_blind_to_a_world_offset_given_in_float64(walk):
    ecn = torch.jit.script(_ecn())
    shift = torch.tensor([1e6, 0.0, -1e6], dtype=torch.float64)
    for a, b in zip(ecn(walk), ecn(walk + shift)):
        assert float((a - b).abs().max()) < 1e-5


@pytest.mark.parametrize("coords", ["last_frame", "root_relative", "global"])
@pytest.mark.parametrize("dtype,value", [(torch.float64, 1e20), (torch.float32, 1e20), (torch.float32, 1e6)])
def test_coordinates_beyond_their_precision_are_an_error_not_nan(scripted, walk, coords, dtype, value):
    intent, forecaster = scripted[coords]
    x = (walk + value).to(dtype)
    hint = "subtract a local origin" if dtype == torch.float64 else "pass float64 gaits"
    with pytest.raises(torch.jit.Error, match="resolves coordinates only to .*" + hint):
        intent(x)
    with pytest.raises(torch.jit.Error, match="resolves coordinates only to"):
        forecaster(x, torch.full((2, 4), 0.25))


def test_global_coordinates_are_limited_by_the_float32_network(scripted, walk):
    """coords=global feeds the coordinates themselves to the float32 network: float64 cannot help."""
    intent, _ = scripted["global"]
    with pytest.raises(torch.jit.Error, match="coords=global"):
        intent(walk + 1e6)


def test_nan_in_an_observed_joint_is_an_error_but_masked_joints_may_hold_anything(scripted, walk):
    intent, _ = scripted["last_frame"]
    x = walk.clone()
    x[0, 3, 2, 1] = float("nan")
    with pytest.raises(torch.jit.Error, match="NaN or inf"):
        intent(x)
    m = torch.ones(x.shape[:3], dtype=torch.bool)
    m[0, 3, 2] = False
    with pytest.raises(torch.jit.Error, match="observed joints contain NaN"):
        intent(x, torch.ones_like(m))
    y_nan = intent(x, m)
    x[0, 3, 2] = 1e30                       # masked: its magnitude does not matter either
    y_big = intent(x, m)
    assert bool(torch.isfinite(y_nan[2]).all())
    assert all(torch.equal(a, b) for a, b in zip(y_nan, y_big))


class _Overflowing(nn.Module):
    """A forecaster whose output overflows float32 (as a diverged model's would)."""

    def __init__(self):
        super().__init__()
        self.pred_frames = T_PRED

    def forward(self, obs: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        return obs[:, -self.pred_frames:] * 1e38 * 1e38


def test_a_non_finite_future_is_an_error(walk):
    intent = torch.jit.script(_intent("last_frame", _Overflowing()))
    with pytest.raises(torch.jit.Error, match="forecaster produced NaN or inf"):
        intent(walk)
