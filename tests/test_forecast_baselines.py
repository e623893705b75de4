import pytest
import torch

from ewarenet.metrics import per_step_errors
from ewarenet.models.baselines import ConstantVelocity, ZeroVelocity, last_observed
from ewarenet.tasks.forecast import ForecastErrors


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
    l2, sq, root, n, nr = per_step_errors(pred, true, mask)
    assert n.tolist() == [32, 31, 32] and nr.tolist() == [2, 2, 2]


def test_baseline_runs_through_train_py(train_cfg):
    from train import train

    m = {}
    for model in ("zero_velocity", "constant_velocity"):
        cfg = train_cfg(["data=synthetic_walks", f"model={model}", "data.source.n=48", "data.source.frames=90",
                         "trainer.enable_progress_bar=false"], name=model)
        m[model] = train(cfg)
        assert m[model]["trained"] is False and "test/mpjpe@30" in m[model]["test"]
    # walkers move: constant velocity beats freezing at one second
    assert m["constant_velocity"]["test"]["test/mpjpe@30"] < m["zero_velocity"]["test"]["test/mpjpe@30"]
    assert m["constant_velocity"]["test"]["test/fde"] < m["zero_velocity"]["test"]["test/fde"]


def test_mismatched_data_and_model_is_a_clear_error(train_cfg):
    from train import train

    with pytest.raises(ValueError, match="needs forecast data"):
        train(train_cfg(["data=synthetic", "model=zero_velocity"]))
    with pytest.raises(ValueError, match="needs emotion data"):
        train(train_cfg(["model=ecn_cpu"], name="b"))      # default data: synthetic_walks
