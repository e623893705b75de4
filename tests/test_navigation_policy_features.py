"""The policy's networks: features-extractor shapes for both variants on sampled observations,
masked pooling over the pedestrian slots, the paper-sized f_traj, policy_kwargs and a PPO update."""
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.utils import obs_as_tensor

from ewarenet.navigation.lidar import Lidar
from ewarenet.navigation.policy.features import (CrowdMoveExtractor, EWareNetExtractor, TrajectoryEncoder,
                                                 policy_kwargs)
from ewarenet.navigation.policy.observation import ObservationConfig, policy_space
from ewarenet.navigation.policy.vec_env import make_vec_env
from tests.policy_fakes import CountingIntent, gait_library


def sampled(space, n=5, seed=0):
    space.seed(seed)
    obs = [space.sample() for _ in range(n)]
    return obs_as_tensor({k: np.stack([o[k] for o in obs]) for k in space.spaces}, "cpu")


@pytest.mark.parametrize("policy, extractor, width", [("ewarenet", EWareNetExtractor, 256 + 64 + 6),
                                                      ("crowdmove", CrowdMoveExtractor, 256 + 6)])
def test_extractor_output_shapes(policy, extractor, width):
    torch.manual_seed(0)
    space = policy_space(policy, Lidar(), ObservationConfig(), 1000.0)
    net = extractor(space)
    out = net(sampled(space))
    assert net.features_dim == width and out.shape == (5, width) and torch.isfinite(out).all()
    if policy == "ewarenet":                                  # the paper's f_enc: two 1x1 convolutions, FC 256
        assert net.f_enc.net[-2].in_features == 16 * 512
    else:                                                     # CrowdMove's own: 32 x 5 / 2, 32 x 3 / 2, FC 256
        convs = [m for m in net.f_enc.net if isinstance(m, torch.nn.Conv1d)]
        assert [(m.out_channels, m.kernel_size[0], m.stride[0]) for m in convs] == [(32, 5, 2), (32, 3, 2)]
        assert net.f_enc.net[-2].in_features == 32 * 128 and net.f_enc.net[-2].out_features == 256
    assert set(space.spaces) == ({"scans", "goal", "velocity", "position", "gaits", "gaits_mask"} if policy == "ewarenet"
                                 else {"scans", "goal", "velocity", "position"})


def test_crowdmove_scan_encoder_sizes_follow_the_beams():
    from ewarenet.navigation.policy.features import CrowdMoveScanEncoder
    enc = CrowdMoveScanEncoder(100, 6.0)                       # 100 -> 49 -> 25 positions
    assert enc(torch.rand(2, 3, 100) * 6).shape == (2, 256) and enc.net[-2].in_features == 32 * 25
    with pytest.raises(ValueError, match="one entry per convolution"):
        CrowdMoveScanEncoder(100, 6.0, channels=(32,))
    with pytest.raises(ValueError, match="too few"):
        CrowdMoveScanEncoder(1, 6.0, kernels=(9, 9))


def test_masked_slots_do_not_count():
    torch.manual_seed(0)
    enc = TrajectoryEncoder((16, 16)).eval()
    images = torch.rand(2, 4, 3, 16, 16)
    mask = torch.tensor([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    a = enc(images, mask)
    images[0, 2:] = torch.rand(2, 3, 16, 16)                   # change only the empty slots
    torch.testing.assert_close(enc(images, mask), a)
    assert a[1].abs().max() == 0                               # no pedestrian: zeros
    torch.testing.assert_close(a[0], enc(images[:1, :2], torch.ones(1, 2))[0])   # the mean over the present ones


def test_paper_sized_trajectory_encoder():
    enc = TrajectoryEncoder((244, 244), channels=(16, 32, 64, 64), kernel=5, features=128).eval()
    assert [m.kernel_size for m in enc.conv if isinstance(m, torch.nn.Conv2d)] == [(5, 5)] * 4
    assert sum(isinstance(m, torch.nn.GroupNorm) for m in enc.conv) == 4
    assert enc(torch.rand(1, 2, 3, 244, 244), torch.ones(1, 2)).shape == (1, 128)
    with pytest.raises(ValueError, match="leave nothing"):
        TrajectoryEncoder((4, 4), channels=(8, 8, 8))


def test_policy_kwargs_and_a_ppo_update(tmp_path):
    kw = policy_kwargs("ewarenet", lidar_channels=(8, 4), traj_features=32)
    assert kw["net_arch"] == {"pi": [128], "vf": [128]} and kw["normalize_images"] is False
    assert kw["features_extractor_class"] is EWareNetExtractor and kw["features_extractor_kwargs"]["traj_features"] == 32
    torch.manual_seed(0)
    env = make_vec_env("ewarenet", "policy_crowd", 2, seed=0, intent=CountingIntent(),
                       library=gait_library(tmp_path / "gaits.npz"))
    model = PPO("MultiInputPolicy", env, policy_kwargs=kw, n_steps=16, batch_size=16, n_epochs=1, seed=0, device="cpu")
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(32)
    assert any((p - q).abs().max() > 0 for p, q in zip(model.policy.parameters(), before))
    assert [m.out_features for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)] == [128]
    action, _ = model.predict(env.reset(), deterministic=True)
    assert action.shape == (2, 2)
    with pytest.raises(ValueError, match="unknown policy"):
        policy_kwargs("dwa")


def test_byte_images_read_as_their_float_counterparts(tmp_path):
    lib = gait_library(tmp_path / "gaits.npz")
    kw = dict(intent=CountingIntent(), library=lib, world_overrides={"lidar": {"fov_deg": 360.0, "range": 30.0}})
    floats = make_vec_env("ewarenet", "policy_crowd", 1, seed=2, **kw)
    kw["intent"] = CountingIntent()
    bytes_ = make_vec_env("ewarenet", "policy_crowd", 1, seed=2, observation={"image_dtype": "uint8"}, **kw)
    a, b = floats.reset(), bytes_.reset()
    assert b["gaits"].dtype == np.uint8 and bytes_.observation_space["gaits"].dtype == np.uint8
    np.testing.assert_array_equal(b["gaits"], np.round(a["gaits"] * 255).astype(np.uint8))
    torch.manual_seed(0)
    fa = EWareNetExtractor(floats.observation_space).eval()
    fb = EWareNetExtractor(bytes_.observation_space).eval()
    fb.load_state_dict(fa.state_dict())
    ta, tb = obs_as_tensor(a, "cpu"), obs_as_tensor(b, "cpu")
    tb = {k: v.float() for k, v in tb.items()}                  # what SB3's preprocessing hands over
    torch.testing.assert_close(fb(tb), fa(ta), atol=5e-3, rtol=0)


def test_empty_slots_leave_no_statistics_that_distort_real_gait_images():
    # the curriculum's first stages show only empty slots; a real image after them must be encoded
    # as it is without them (BatchNorm's running variance went to ~0 there and scaled it by ~300)
    from ewarenet.navigation.policy.features import TrajectoryEncoder
    torch.manual_seed(0)
    enc = TrajectoryEncoder((16, 16))
    real = torch.rand(1, 1, 3, 16, 16)
    enc.eval()
    before = enc(real, torch.ones(1, 1))
    enc.train()
    for _ in range(20):                                   # training steps on empty slots only
        enc(torch.zeros(8, 4, 3, 16, 16), torch.zeros(8, 4))
    enc.eval()
    torch.testing.assert_close(enc(real, torch.ones(1, 1)), before)
