"""The policy's observation: comfort-shaped scans (exact contours of comfort.py's Gaussian, never
longer than the raw scan, longer spaces for a sad pedestrian than a happy one), f_traj's poses and
images, and the numpy gait image against the training package's embedding."""
import numpy as np
import pytest
import torch

from ewarenet import contract
from ewarenet.models.embedding import gait_to_image as torch_gait_to_image
from ewarenet.navigation import comfort as cs
from ewarenet.navigation.lidar import Lidar
from ewarenet.navigation.policy.observation import (ObservationConfig, comfort_scan, contour_ranges, gait_images,
                                                    trajectory_poses)
from ewarenet.navigation.predictors import Forecast

CFG = ObservationConfig(comfort_steps=0)


def one_pedestrian(emotion: str, at=(2.0, 0.0), heading=np.pi, group=0, future=None):
    """A forecast of one standing pedestrian at ``at`` (robot frame) facing ``heading``, C_i from a sure emotion."""
    probs = np.eye(4)[[cs.EMOTIONS.index(emotion)]]
    C = cs.comfort_multiplier(probs, np.array([group]))
    fut = np.repeat(np.asarray(at, float)[None, None], 3, axis=1) if future is None else np.asarray(future, float)[None]
    return Forecast(np.asarray(at, float)[None], fut, 0.1, np.array([heading]), C, np.array([0]))


def raw_scan(lidar, at=(2.0, 0.0)):
    return lidar.scan(np.zeros(2), 0.0, np.zeros((0, 2, 2)), np.asarray(at, float)[None], np.array([0.25]))


@pytest.mark.parametrize("emotion", ["happy", "sad"])
def test_shaped_scan_is_never_longer_and_matches_the_contour_ahead(emotion):
    lidar = Lidar(beams=181)
    f = one_pedestrian(emotion)
    raw = raw_scan(lidar)
    shaped = comfort_scan(raw, lidar.angles(), f, CFG)
    assert (shaped <= raw + 1e-6).all() and (shaped < raw - 0.3).any()
    # straight at a pedestrian facing the robot: its front contour, 2 sqrt(2 ln(C / t)) m before its centre
    front = cs.VEGA_SIGMAS["front"] * np.sqrt(2 * np.log(f.C[0] / CFG.comfort_threshold))
    assert shaped[90] == pytest.approx(2.0 - front, abs=1e-5)


def test_a_sad_pedestrian_reads_nearer_than_a_happy_one_in_the_same_place():
    lidar = Lidar(beams=181)
    raw = raw_scan(lidar)
    sad, happy = (comfort_scan(raw, lidar.angles(), one_pedestrian(e), CFG) for e in ("sad", "happy"))
    assert (sad <= happy + 1e-9).all() and (sad < happy - 0.05).sum() >= 10
    assert sad[90] < happy[90] - 0.3
    # seen from behind (view group 2: v_g = 0) or with a C_i below the threshold: only the body
    np.testing.assert_array_equal(comfort_scan(raw, lidar.angles(), one_pedestrian("sad", group=2), CFG), raw.astype(np.float32))


def test_contours_match_comfort_field_sampled_along_the_beams():
    rng = np.random.default_rng(0)
    angles = np.linspace(-np.pi, np.pi, 73)
    d = np.stack([np.cos(angles), np.sin(angles)], 1)
    pos, heading, C = rng.uniform(-4, 4, (3, 2)), rng.uniform(-np.pi, np.pi, 3), rng.uniform(0.8, 1.2, 3)
    pos[0] = [0.3, 0.2]                                 # the robot inside this one's contour
    got = contour_ranges(d, pos, heading, C, 0.7)
    t = np.arange(0, 12, 0.002)
    for b in range(len(d)):
        pts = t[:, None] * d[b]
        g = cs.comfort_field(pts, pos, heading, C)            # (3, Q)
        inside0 = g[0, 0] >= 0.7
        g[0] = 0.0 if inside0 else g[0]
        hit = np.flatnonzero(g.max(0) >= 0.7)
        want = t[hit[0]] if len(hit) else np.inf
        if inside0 and d[b] @ pos[0] > 0:
            want = 0.0                                      # inside: 0 towards the pedestrian
        assert got[b] == pytest.approx(want, abs=0.005), b


def test_contours_sit_on_present_and_predicted_positions():
    lidar = Lidar(beams=181)
    raw = np.full(181, 6.0)
    walking = one_pedestrian("neutral", at=(3.0, 2.0), heading=-np.pi / 2, future=[[3.0, 1.5], [3.0, 1.0], [3.0, 0.5]])
    present_only = comfort_scan(raw, lidar.angles(), walking, CFG)
    ahead = comfort_scan(raw, lidar.angles(), walking, ObservationConfig(comfort_steps=1))   # + the last predicted
    assert (ahead <= present_only).all() and ahead[90] < present_only[90] - 0.5       # the beam straight ahead


def _gait(t, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.normal(size=(t, 16, 3)) + np.linspace(0, 2, t)[:, None, None]).astype(np.float32)


@pytest.mark.parametrize("size", [(16, 16), (244, 244), (32, 24)])
@pytest.mark.parametrize("length, t, centre", [(18, 18, False), (75, 30, True), (18, 40, True)])
def test_numpy_gait_image_matches_the_training_embedding(size, length, t, centre):
    g = np.stack([_gait(t, 1), 3 * _gait(t, 2) - 1])
    ours = contract.gait_to_image(g, size, length=length, center_root=centre)
    ref = torch_gait_to_image(torch.from_numpy(g), list(size), length=length, center_root=centre).numpy()
    assert ours.shape == ref.shape == (2, 3, *size) and ours.dtype == np.float32
    np.testing.assert_allclose(ours, ref, atol=2e-3)
    assert ours.min() >= -1e-3 and ours.max() <= 255 + 1e-3


def test_trajectory_poses_are_observed_then_predicted_at_the_models_rate():
    fps, model_fps = 10.0, 30.0
    t = np.arange(5) / fps                                        # a root moving 1 m/s along x
    observed = np.zeros((1, 5, 16, 3), np.float32)
    observed[..., 0] = t[None, :, None]
    predicted = np.zeros((1, 4, 16, 3), np.float32)
    predicted[..., 0] = (0.4 + np.arange(1, 5) / model_fps)[None, :, None]
    poses = trajectory_poses(observed, fps, model_fps, predicted, 6, 3)
    np.testing.assert_allclose(poses[0, :, 0, 0], 0.4 + np.arange(-5, 4) / model_fps, atol=1e-6)   # consecutive
    short = trajectory_poses(observed, fps, model_fps, predicted, 16, 2)   # 13 observed frames: the oldest repeated
    assert short.shape == (1, 18, 16, 3) and (short[0, :4, 0, 0] == 0).all()


def test_gait_images_keep_the_nearest_pedestrians_and_mask_the_rest():
    cfg = ObservationConfig(pedestrians=3, image_size=(8, 8), poses=6, predicted_poses=2)
    n = 2
    rng = np.random.default_rng(1)
    gaits = rng.normal(size=(4, 5, 16, 3)).astype(np.float32)
    present = np.array([[3.0, 0.0], [1.0, 0.5]])
    f = Forecast(present, np.zeros((n, 4, 2)), 0.1, np.zeros(n), np.ones(n), np.array([2, 0]),
                 rng.normal(size=(n, 4, 16, 3)))
    images, mask = gait_images({"gaits": gaits}, f, cfg, 10.0, 10.0, 4)
    assert images.shape == (3, 3, 8, 8) and mask.tolist() == [1, 1, 0]
    assert images.min() >= 0 and images.max() <= 1 and images[2].max() == 0
    # slot 0 holds the nearest (observation slot 0, forecast row 1): its image is its own poses'
    shift = present[1] - np.array([gaits[0, -1, 0, 2], gaits[0, -1, 0, 0]])        # plane (X, Y) = gait (z, x)
    s3 = np.array([shift[1], 0.0, shift[0]], np.float32)
    poses = np.concatenate([gaits[0, -4:] + s3, f.gaits[1, :2]])[None]
    np.testing.assert_allclose(images[0], contract.gait_to_image(poses, (8, 8), length=6, center_root=False)[0] / 255,
                               atol=1e-5)
    empty, none = gait_images({"gaits": gaits}, Forecast.empty(4), cfg, 10.0, 10.0, 4)
    assert none.sum() == 0 and empty.max() == 0


def test_the_goal_reads_polar_by_default_or_cartesian():
    from ewarenet.navigation.policy.observation import goal_input
    np.testing.assert_allclose(goal_input([3.0, 4.0], "polar"), [5.0, np.arctan2(4, 3)], rtol=1e-6)
    np.testing.assert_allclose(goal_input([-1.0, -1e-9], "polar"), [1.0, -np.pi], rtol=1e-6)   # behind: +-pi
    assert goal_input([3.0, -4.0], "cartesian").tolist() == [3.0, -4.0]
    assert ObservationConfig().goal == "polar"
    with pytest.raises(ValueError, match="goal must be one of"):
        ObservationConfig(goal="spherical")
