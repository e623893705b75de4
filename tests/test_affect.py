"""The affective features (ewarenet.models.affect) on hand-made skeletons, against values worked out by hand."""
import math

import numpy as np
import pytest
import torch

from ewarenet.models import affect
from ewarenet.models.affect import FEATURES, affective_features
from ewarenet.models.affective import AffectiveConfig, AffectiveNet, RunningStandardize
from ewarenet.data.skeleton import body_heading, rotate_y
from ewarenet.data.synthetic import synthetic_emotion_records

FPS = 30.0
# a standing skeleton, heading 0 (faces -z, left side at -x), canonical joint order
POSE = np.array([
    [0.0, 1.0, 0.0], [0.0, 1.25, 0.0], [0.0, 1.5, 0.0], [0.0, 1.75, 0.0],        # root, spine, neck, head
    [-0.2, 1.4, 0.0], [-0.25, 1.2, 0.0], [-0.3, 1.0, -0.4],                       # left shoulder, elbow, hand
    [0.2, 1.4, 0.0], [0.25, 1.2, 0.0], [0.3, 1.0, 0.4],                           # right shoulder, elbow, hand
    [-0.1, 1.0, 0.0], [-0.1, 0.5, 0.0], [-0.1, 0.0, 0.0],                         # left hip, knee, foot
    [0.1, 1.0, 0.0], [0.1, 0.5, 0.0], [0.1, 0.0, 0.0],                            # right hip, knee, foot
], dtype=np.float32)
HEIGHT = 0.75 + 1.0       # trunk root-spine-neck-head 3 x 0.25, leg foot-knee-hip 2 x 0.5


def feature(values: torch.Tensor, name: str) -> torch.Tensor:
    return values[..., FEATURES.index(name)]


def three_frames() -> torch.Tensor:
    """POSE, with the left hand moving +z by 0.3 then 0.6 (speeds 9 and 18 /s, acceleration 270 /s^2)."""
    g = np.repeat(POSE[None], 3, 0)
    g[1, 6, 2] += 0.3
    g[2, 6, 2] += 0.9
    return torch.from_numpy(g)[None]


def test_posture_features_match_hand_computed_values():
    f = affective_features(torch.from_numpy(POSE)[None, None], FPS)[0]
    assert torch.allclose(affect.body_height(torch.from_numpy(POSE)[None, None]), torch.tensor([HEIGHT]))
    # shoulders 0.2 out and 0.1 below the neck: 2 atan(2) at the neck, atan(1/2) at each shoulder
    assert feature(f, "angle_neck_shoulders") == pytest.approx(2 * math.atan(2.0), abs=1e-6)
    assert feature(f, "angle_left_shoulder") == pytest.approx(math.atan(0.5), abs=1e-6)
    assert feature(f, "angle_head_vertical") == pytest.approx(0.0, abs=1e-6)
    # left hand - root = (-0.3, 0, -0.4): 0.5 long
    assert feature(f, "dist_left_hand_root") == pytest.approx(0.5 / HEIGHT, abs=1e-6)
    assert feature(f, "dist_feet") == pytest.approx(0.2 / HEIGHT, abs=1e-6)
    # feet 0.2 apart, root 1 above them: area 0.1; hands-neck: |(-0.4, 0, 0.3)| / 2 = 0.25
    assert feature(f, "area_feet_root") == pytest.approx(0.1 / HEIGHT ** 2, abs=1e-6)
    assert feature(f, "area_hands_neck") == pytest.approx(0.25 / HEIGHT ** 2, abs=1e-6)
    # bounding box 0.6 x 1.75 x 0.8
    assert feature(f, "volume") == pytest.approx(0.6 * 1.75 * 0.8 / HEIGHT ** 3, abs=1e-6)
    assert feature(f, "heading_sin") == pytest.approx(0.0, abs=1e-6)
    assert feature(f, "heading_cos") == pytest.approx(1.0, abs=1e-6)


def test_speed_acceleration_and_jerk_of_a_moving_hand():
    f = affective_features(three_frames(), FPS)[0]
    assert feature(f, "speed_left_hand") == pytest.approx((0.3 + 0.6) / 2 * FPS / HEIGHT, rel=1e-5)
    assert feature(f, "accel_left_hand") == pytest.approx(0.3 * FPS ** 2 / HEIGHT, rel=1e-5)
    assert feature(f, "jerk_left_hand") == 0.0          # three frames have no third difference
    assert feature(f, "speed_right_hand") == 0.0
    # the distance to the root is averaged over the three frames
    z = np.array([-0.4, -0.1, 0.5])
    assert feature(f, "dist_left_hand_root") == pytest.approx(np.hypot(0.3, z).mean() / HEIGHT, rel=1e-5)


def swinging_feet(period: int, amplitude: float, frames: int) -> torch.Tensor:
    """POSE with the legs (hip, knee, foot: bone lengths kept) swinging +-amplitude along z in
    antiphase, one cycle per ``period`` frames."""
    t = np.arange(frames)
    g = np.repeat(POSE[None], frames, 0)
    swing = amplitude * np.sin(2 * np.pi * t / period)
    g[:, 10:13, 2] += swing[:, None]
    g[:, 13:16, 2] -= swing[:, None]
    return torch.from_numpy(g)[None]


def test_cycle_time_cadence_and_stride_of_swinging_feet():
    period, amplitude = 32, 0.3
    f = affective_features(swinging_feet(period, amplitude, 4 * period), FPS)[0]
    assert feature(f, "cycle_time") == pytest.approx(period / FPS, rel=0.01)
    assert feature(f, "cadence") == pytest.approx(2 * FPS / period, rel=0.01)     # two steps per cycle
    # feet up to 2 x amplitude apart (a step); a stride is two steps
    assert feature(f, "stride_length") == pytest.approx(4 * amplitude / HEIGHT, rel=0.01)
    # shorter than one cycle (the forecaster's 30 frames) still close
    short = affective_features(swinging_feet(period, amplitude, 30), FPS)[0]
    assert feature(short, "cycle_time") == pytest.approx(period / FPS, rel=0.1)


def test_still_feet_give_the_longest_cycle_not_infinity():
    f = affective_features(torch.from_numpy(np.repeat(POSE[None], 10, 0))[None], FPS)[0]
    assert feature(f, "cycle_time") == pytest.approx(affect.MAX_CYCLE_S)
    assert torch.isfinite(f).all()


@pytest.fixture(scope="module")
def walkers() -> torch.Tensor:
    records = synthetic_emotion_records(n=8, seed=0).records
    return torch.from_numpy(np.stack([r.gait for r in records]))


def test_features_are_scale_free_and_view_invariant_except_the_heading(walkers):
    f = affective_features(walkers, FPS)
    assert torch.allclose(affective_features(0.75 * walkers, FPS), f, rtol=1e-4, atol=1e-5)
    rotated = torch.from_numpy(rotate_y(walkers.numpy(), 130.0))
    g = affective_features(rotated, FPS)
    view_free = [i for i in range(len(FEATURES)) if i not in affect.HEADING]
    assert torch.allclose(g[:, view_free], f[:, view_free], rtol=1e-3, atol=1e-4)
    turned = degrees(g[:, list(affect.HEADING)]) - degrees(f[:, list(affect.HEADING)])
    assert np.allclose(turned % 360, 130.0, atol=1e-2)


def degrees(sin_cos: torch.Tensor) -> np.ndarray:
    return np.rad2deg(np.arctan2(sin_cos[:, 0].numpy(), sin_cos[:, 1].numpy())) % 360


def test_heading_agrees_with_body_heading(walkers):
    for a in (15.0, 100.0, 225.0, 340.0):
        g = rotate_y(walkers.numpy(), a)
        sin_cos = affective_features(torch.from_numpy(g), FPS)[:, list(affect.HEADING)]
        got = degrees(sin_cos)
        want = body_heading(g).mean(1)        # the walkers face one way throughout
        assert np.allclose(got, want, atol=0.5) and np.allclose(got, a, atol=0.5)


def test_scripted_features_equal_eager(walkers):
    scripted = torch.jit.script(affective_features)
    assert torch.equal(scripted(walkers, FPS), affective_features(walkers, FPS))


def test_short_and_2d_gaits_give_finite_features(walkers):
    for t in (1, 2, 3):
        assert torch.isfinite(affective_features(walkers[:, :t], FPS)).all()
    image = walkers[..., :2] * torch.tensor([1.0, -1.0])          # x, y down
    f = affective_features(image, FPS)
    assert torch.isfinite(f).all() and torch.allclose(feature(f, "heading_cos").abs(), torch.ones(8))


def test_unknown_feature_names_are_named():
    with pytest.raises(ValueError, match=r"unknown affective feature\(s\) \['stride'\]; known: volume"):
        affect.feature_index(["cadence", "stride"])


def test_running_standardize_keeps_the_exact_statistics_of_what_it_trained_on():
    x = torch.randn(50, 3, generator=torch.Generator().manual_seed(0)) * torch.tensor([1.0, 10.0, 0.01]) + 5.0
    s = RunningStandardize(3)
    s.train()
    for batch in x.split(16):           # 16, 16, 16, 2: the statistics do not depend on the batching
        s(batch)
    s.eval()
    before = s.total.clone()
    z = s(x)
    assert torch.equal(s.total, before), "evaluation changed the statistics"
    assert torch.allclose(z.mean(0), torch.zeros(3), atol=1e-4)
    assert torch.allclose(z.std(0, unbiased=False), torch.ones(3), atol=1e-3)


def test_affective_net_logistic_option_scripts_and_matches_eager(walkers):
    for hidden in ([], [8]):
        net = AffectiveNet(AffectiveConfig(gait_length=40, hidden=hidden)).eval()
        assert len([m for m in net.mlp if isinstance(m, torch.nn.Linear)]) == len(hidden) + 1
        scripted = torch.jit.script(net)
        assert torch.allclose(scripted(walkers), net(walkers), atol=1e-6)
        assert net(walkers).shape == (8, 16)
    with pytest.raises(ValueError, match="fps must be > 0"):
        AffectiveConfig(fps=0.0)
