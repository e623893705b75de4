import pytest
import torch

from ewarenet.training.metrics import ForecastErrors, per_step_errors
from ewarenet.models.constant_velocity import ConstantVelocity
from ewarenet.models.masks import last_observed
from ewarenet.models.root_velocity import RootVelocity
from ewarenet.models.zero_velocity import ZeroVelocity


def _line(n=3, t=10, v=0.1):
    """Joints moving in a straight line at v per frame."""
    steps = torch.arange(t, dtype=torch.float32).view(1, t, 1, 1)
    return torch.ones(n, 1, 16, 3) + v * steps


def test_constant_velocity_is_exact_on_straight_lines_and_zero_velocity_freezes():
    g = _line(t=15)
    obs, fut = g[:, :10], g[:, 10:]
    mask = torch.ones(obs.shape[:3], dtype=torch.bool)
    torch.testing.assert_close(ConstantVelocity(5)(obs, mask, torch.zeros(3, 4)), fut)
    zv = ZeroVelocity(5)(obs, mask, torch.zeros(3, 4))
    assert torch.equal(zv, obs[:, -1:].expand(-1, 5, -1, -1))


def test_baselines_use_the_last_observed_frame_of_each_joint():
    g = _line(t=10)
    mask = torch.ones(g.shape[:3], dtype=torch.bool)
    mask[:, -2:, 3] = False                     # joint 3 unobserved in the last two frames
    last = last_observed(g, mask)
    torch.testing.assert_close(last[:, 3], g[:, 7, 3])
    torch.testing.assert_close(last[:, 2], g[:, 9, 2])
    never = mask.clone()
    never[:, :, 6] = False                      # joint 6 never observed: it takes the root's last sighting
    torch.testing.assert_close(last_observed(g, never)[:, 6], g[:, 9, 0])
    assert torch.jit.script(ConstantVelocity(4))(g, mask, torch.zeros(3, 4)).shape == (3, 4, 16, 3)


def _walker(t=40, v=0.05):
    """A body translating at v per frame along x while one 'arm' (joint 5) swings back and forth."""
    steps = torch.arange(t, dtype=torch.float32)
    g = torch.randn(1, 1, 16, 3, generator=torch.Generator().manual_seed(0)).repeat(2, t, 1, 1)
    g[..., 0] += v * steps.view(1, t, 1)
    g[:, :, 5, 2] += 0.3 * torch.sin(steps / 3.0)
    return g


def test_root_velocity_carries_the_last_pose_along_the_root_path():
    g = _walker()
    obs, fut = g[:, :30], g[:, 30:]
    mask = torch.ones(obs.shape[:3], dtype=torch.bool)
    pred = torch.jit.script(RootVelocity(10))(obs, mask, torch.zeros(2, 4))
    # the body's translation is extrapolated exactly; the swinging joint keeps its last offset
    still = [j for j in range(16) if j != 5]
    torch.testing.assert_close(pred[:, :, still], fut[:, :, still])
    torch.testing.assert_close(pred[:, :, 5] - pred[:, :, 0], (obs[:, -1, 5] - obs[:, -1, 0])[:, None].expand(-1, 10, -1))
    # per-joint constant velocity turns the swing into a straight line and loses to it on the swinging joint
    cv = ConstantVelocity(10)(obs, mask, torch.zeros(2, 4))
    assert (cv[:, :, 5] - fut[:, :, 5]).norm(dim=-1).mean() > (pred[:, :, 5] - fut[:, :, 5]).norm(dim=-1).mean()


def test_root_velocity_with_hidden_frames_and_a_root_seen_once():
    g = _walker()
    obs, fut = g[:, :30], g[:, 30:]
    mask = torch.ones(obs.shape[:3], dtype=torch.bool)
    mask[0, :4, 0] = False                       # root hidden at the start and end: velocity from what is seen
    mask[0, -3:, 0] = False
    mask[0, -2:, 7] = False                      # a joint hidden at the end moves on from its last sighting
    pred = RootVelocity(10)(obs, mask, torch.zeros(2, 4))
    torch.testing.assert_close(pred[0, :, [0, 7, 9]], fut[0, :, [0, 7, 9]])
    once = torch.zeros_like(mask)
    once[:, 10] = True                           # everything seen in one frame only: no velocity, freeze
    frozen = RootVelocity(10)(obs, once, torch.zeros(2, 4))
    torch.testing.assert_close(frozen, obs[:, 10:11].expand(-1, 10, -1, -1))


def test_root_relative_mpjpe_ignores_the_trajectory_and_needs_the_root():
    true = _walker(t=5)
    shifted = true + torch.tensor([0.3, 0.0, 0.4])            # the whole body 0.5 off: pose perfect
    mask = torch.ones(true.shape[:3], dtype=torch.bool)
    m = ForecastErrors(5)
    m.update(shifted, true, mask)
    e = m.compute()
    assert float(e["mpjpe"]) == pytest.approx(0.5) and float(e["rr_mpjpe"]) == pytest.approx(0.0, abs=1e-6)
    bent = true.clone()
    bent[:, :, 3] += torch.tensor([0.0, 0.2, 0.0])            # one joint of 15 off by 0.2
    mask[:, 2, 0] = False                                      # frame 2 has no root: not counted
    m.reset()
    m.update(bent, true, mask)
    e = m.compute()
    assert float(e["rr_mpjpe"]) == pytest.approx(0.2 / 15, rel=1e-5)
    assert torch.isnan(e["rr_mpjpe_step"][2]) and float(e["rr_mpjpe_step"][0]) == pytest.approx(0.2 / 15, rel=1e-5)


def test_metrics_are_masked_l2_and_squared():
    pred = torch.zeros(2, 3, 16, 3)
    true = torch.zeros(2, 3, 16, 3)
    true[..., 0] = 3.0
    true[..., 1] = 4.0                          # every joint 5 away
    mask = torch.ones(2, 3, 16, dtype=torch.bool)
    true[0, 1, 5] = 1000.0
    mask[0, 1, 5] = False                       # an unobserved future joint never counts
    m = ForecastErrors(3)
    m.update(pred, true, mask)
    e = m.compute()
    assert float(e["mpjpe"]) == pytest.approx(5.0) and float(e["mse"]) == pytest.approx(25.0)
    assert float(e["ade"]) == pytest.approx(5.0) and float(e["fde"]) == pytest.approx(5.0)
    l2, sq, root, n, nr, rr, n_rr = per_step_errors(pred, true, mask)
    assert n.tolist() == [32, 31, 32] and nr.tolist() == [2, 2, 2] and n_rr.tolist() == [30, 29, 30]


def test_baseline_runs_through_train_py(train_cfg):
    from train import train

    m = {}
    for model in ("zero_velocity", "constant_velocity", "root_velocity"):
        cfg = train_cfg(["data=synthetic_walks", f"model={model}", "data.source.n=48", "data.source.frames=90",
                         "trainer.enable_progress_bar=false"], name=model)
        m[model] = train(cfg)
        assert m[model]["trained"] is False and "test/mpjpe@30" in m[model]["test"]
    # walkers move: constant velocity beats freezing at one second
    assert m["constant_velocity"]["test"]["test/mpjpe@30"] < m["zero_velocity"]["test"]["test/mpjpe@30"]
    assert m["constant_velocity"]["test"]["test/fde"] < m["zero_velocity"]["test"]["test/fde"]
    # moving the last pose along the root's path beats extrapolating every joint on its own
    assert m["root_velocity"]["test"]["test/mpjpe@30"] < m["constant_velocity"]["test"]["test/mpjpe@30"]
    assert "test/rr_mpjpe@30" in m["root_velocity"]["test"]


def test_mismatched_data_and_model_is_a_clear_error(train_cfg):
    from train import train

    with pytest.raises(ValueError, match="needs forecast data"):
        train(train_cfg(["data=synthetic", "model=zero_velocity"]))
    with pytest.raises(ValueError, match="needs emotion data"):
        train(train_cfg(["model=ecn_cpu"], name="b"))      # default data: synthetic_walks
