"""Full-body pedestrians: a walking cycle measured from a library gait (period, stride, direction),
carried along a path (root on the path, facing along the velocity, phase advanced by distance),
observed in the robot's frame; bad library files and artifacts that do not fit the world fail
naming the file / array / manifest field."""
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from ewarenet.contract import CANONICAL_JOINTS
from ewarenet.navigation import ENV_ID
from ewarenet.navigation.body import PHASES, Bodies, J, extract_cycle, gait_period, load_library
from ewarenet.navigation.intent import IntentModel, check_fit, gait_to_plane
from ewarenet.navigation.scenario import load_scenario
from ewarenet.navigation.world import SocialNavEnv

FPS, PERIOD, SPEED = 30.0, 30, 1.2           # one cycle per second: stride 1.2 m


def hand_gait(frames=120, heading_deg=30.0, speed=SPEED, period=PERIOD, fps=FPS) -> np.ndarray:
    """A stick walker on a straight line at ``heading_deg`` (ground plane): root bobbing twice per
    cycle, feet swinging +-0.3 m along the walking direction in antiphase, hips 0.2 m apart across it."""
    t = np.arange(frames)
    swing = 0.3 * np.sin(2 * np.pi * t / period)
    fwd = np.zeros((frames, 16, 2))                       # (along, left) offsets from the root
    fwd[:, J["left_foot"], 0], fwd[:, J["right_foot"], 0] = swing, -swing
    for side, sign in (("left", 1), ("right", -1)):
        for name in ("hip", "knee", "foot", "shoulder", "elbow", "hand"):
            fwd[:, J[f"{side}_{name}"], 1] = 0.1 * sign
    heights = np.array([0.9, 1.2, 1.5, 1.7, 1.45, 1.2, 1.0, 1.45, 1.2, 1.0, 0.9, 0.5, 0.05, 0.9, 0.5, 0.05])
    a = np.deg2rad(heading_deg)
    d, left = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
    root = (speed * t / fps)[:, None] * d
    ground = root[:, None] + fwd[..., :1] * d + fwd[..., 1:] * left
    y = heights[None] + 0.02 * np.cos(4 * np.pi * t / period)[:, None]
    return np.stack([ground[..., 1], y, ground[..., 0]], axis=-1).astype(np.float32)    # camera axes: x = Y, z = X


def write_library(path, gaits, emotion=None, **extra):
    arrays = {"gaits": np.asarray(gaits, np.float32), "fps": np.float64(FPS), **extra}
    if emotion is not None:
        arrays["emotion"] = np.asarray(emotion, np.int64)
    np.savez(path, **arrays)
    return path


@pytest.fixture
def library(tmp_path):
    return load_library(write_library(tmp_path / "lib.npz", [hand_gait(), hand_gait(heading_deg=-100, speed=0.9)],
                                      emotion=[0, 1]))


def ground_facing(frames) -> np.ndarray:
    """Heading (rad) of the hips' forward normal: the left hip lies 90 degrees counter-clockwise of forward."""
    g = gait_to_plane(frames[..., J["left_hip"], :] - frames[..., J["right_hip"], :])
    return np.arctan2(-g[..., 0], g[..., 1])


def test_a_cycle_has_the_gaits_period_and_stride_and_walks_forward():
    gait = hand_gait()
    assert gait_period(gait, FPS) == pytest.approx(PERIOD, abs=0.3)
    cycle, stride, period = extract_cycle(gait, FPS)
    assert cycle.shape == (PHASES, 16, 3)
    assert stride == pytest.approx(SPEED * PERIOD / FPS, rel=0.01)          # 1.2 m per cycle
    root = cycle[:, J["root"]]
    np.testing.assert_allclose(root[:, [0, 2]], 0.0, atol=1e-3)            # horizontal travel gone
    assert root[:, 1].max() - root[:, 1].min() == pytest.approx(0.04, abs=0.005)   # vertical bob kept
    np.testing.assert_allclose(ground_facing(cycle), 0.0, atol=1e-3)       # walking along +X (gait +z)
    # the left foot swings forward (+z) and back once per cycle
    assert np.ptp(cycle[:, J["left_foot"], 2]) == pytest.approx(0.6, abs=0.02)
    slow, _, p = extract_cycle(hand_gait(period=40, speed=0.8), FPS)
    assert p == pytest.approx(40, abs=0.3)


def test_carried_bodies_keep_the_root_on_the_path_and_face_along_the_velocity(library):
    bodies = Bodies(library, FPS, window=31)
    vel = np.array([[SPEED * np.cos(2.0), SPEED * np.sin(2.0)], [0.0, 0.0]])
    pos = np.array([[1.0, 2.0], [-3.0, 0.5]])
    bodies.reset(pos, vel, emotion=np.array([0, 1]), rng=np.random.default_rng(0))
    start = bodies.frames.copy()
    for k in range(1, 11):                                                   # 1 s at dt 0.1
        bodies.step(pos + k * 0.1 * vel, 0.1)
    f = bodies.frames                                                        # 31 frames: t = 0 .. 1 s
    path = pos[0] + (np.arange(31) / FPS)[:, None] * vel[0]
    np.testing.assert_allclose(gait_to_plane(f[0, :, J["root"]]), path, atol=1e-4)
    np.testing.assert_allclose(ground_facing(f[0]), 2.0, atol=1e-3)
    # one stride walked (1.2 m at 1.2 m per cycle): the same pose relative to the root, one cycle on
    local = f[0] - f[0, :, :1] * [1, 0, 1]
    np.testing.assert_allclose(local[-1], local[0], atol=1e-3)
    along = gait_to_plane(local[:, J["left_foot"]]) @ [np.cos(2.0), np.sin(2.0)]
    assert np.ptp(along) == pytest.approx(0.6, abs=0.02)                     # the swing, once over the stride
    assert along[15] == pytest.approx(-along[0], abs=0.01)                   # half a cycle on: the other side
    # standing still: a frozen pose (and its facing kept) through the window and after
    np.testing.assert_allclose(f[1], start[1], atol=1e-6)
    np.testing.assert_allclose(f[1], f[1, :1].repeat(31, 0), atol=1e-6)


def test_phase_advances_with_distance_not_time(library):
    bodies = Bodies(library, FPS, window=61)
    vel = np.array([[SPEED / 2, 0.0], [SPEED, 0.0]])                        # half speed: half a cycle per second
    bodies.reset(np.zeros((2, 2)), vel, emotion=np.array([0, 0]), rng=np.random.default_rng(1))
    p0 = bodies.phase.copy()
    for k in range(1, 11):
        bodies.step(k * 0.1 * vel, 0.1)
    walked = np.array([0.6, 1.2]) / bodies.stride                          # cycles: ~0.5 and ~1 (stride ~1.2 m)
    np.testing.assert_allclose((bodies.phase - p0 - walked + 0.5) % 1.0 - 0.5, 0.0, atol=1e-9)
    np.testing.assert_allclose(walked, [0.5, 1.0], atol=1e-3)
    for k in range(11, 21):
        bodies.step(k * 0.1 * vel, 0.1)
    local = bodies.frames[0] - bodies.frames[0, :, :1] * [1, 0, 1]
    np.testing.assert_allclose(local[60], local[0], atol=1e-3)              # 2 s: one stride, same pose
    # the left foot swings as 0.3 sin(2 pi phase + c): one full swing in the 2 s the stride took
    foot, k = local[:60, J["left_foot"], 2], np.arange(60) / 60
    a, b = 2 * np.mean(foot * np.sin(2 * np.pi * k)), 2 * np.mean(foot * np.cos(2 * np.pi * k))
    assert np.hypot(a, b) == pytest.approx(0.3, abs=0.005)


def test_cycles_follow_emotion_when_the_library_has_labels(library):
    bodies = Bodies(library, FPS, window=5)
    bodies.reset(np.zeros((6, 2)), np.ones((6, 2)), emotion=np.array([0, 1, 0, 1, 3, 3]), rng=np.random.default_rng(2))
    assert bodies.cycle[:4].tolist() == [0, 1, 0, 1]                        # emotion 3: none labelled, any cycle
    bodies.step(np.full((6, 2), 0.1), 0.1, emotion=np.array([1, 1, 0, 1, 3, 3]))
    assert bodies.cycle[0] == 1


def scene(**over):
    """One pedestrian 3 m straight ahead of a robot facing +Y, walking away from it."""
    base = dict(arena=[-6, -6, 6, 6], robot={"start": [0, 0], "goal": [0, 5], "heading": float(np.pi / 2), "jitter": 0.0},
                crowd={"n": 1, "flows": [{"start": [0, 3, 0, 3], "goal": [0, 9, 0, 9]}], "reacts_to_robot": False},
                lidar={"beams": 32})
    return {**base, **over}


def test_observed_gaits_are_in_the_robots_frame(tmp_path):
    lib = write_library(tmp_path / "lib.npz", [hand_gait()])
    env = SocialNavEnv("empty", body={"library": str(lib), "fps": 30.0, "window": 12}, **scene())
    obs, info = env.reset(seed=0)
    assert obs["gaits"].shape == (1, 12, 16, 3) and obs["gaits"].dtype == np.float32
    root = obs["gaits"][0, -1, J["root"]]
    assert root[2] == pytest.approx(3.0, abs=1e-4) and root[0] == pytest.approx(0.0, abs=1e-4)   # z ahead, x left
    assert root[1] == pytest.approx(0.9, abs=0.03)                           # y up: the hip height
    # walking away from the robot: facing +X (gait +z) in the robot's frame, +Y (pi/2) in the world's
    np.testing.assert_allclose(ground_facing(obs["gaits"][0]), 0.0, atol=1e-3)
    world = info["people_gaits"][0]
    np.testing.assert_allclose(gait_to_plane(world[-1, J["root"]]), [0.0, 3.0], atol=1e-4)
    np.testing.assert_allclose(ground_facing(world), np.pi / 2, atol=1e-3)
    for _ in range(3):
        obs, _, _, _, info = env.step(np.zeros(2))
    np.testing.assert_allclose(gait_to_plane(info["people_gaits"][0, -1, J["root"]]), info["people_xy"][0], atol=1e-4)
    # turned away, the robot sees nobody: zeros
    env = SocialNavEnv("empty", body={"library": str(lib)}, **scene(robot={"start": [0, 0], "goal": [0, 5],
                                                                             "heading": float(-np.pi / 2), "jitter": 0.0}))
    obs, _ = env.reset(seed=0)
    assert obs["pedestrians_visible"][0] == 0 and not obs["gaits"].any()


def test_a_pedestrian_walking_at_the_robot_is_seen_at_heading_0(tmp_path):
    # the artifact's view group 0 (v_g = 1) is a walker facing the camera: heading 0, facing -z
    lib = write_library(tmp_path / "lib.npz", [hand_gait()])
    towards = scene(crowd={"n": 1, "flows": [{"start": [0, 3, 0, 3], "goal": [0, -9, 0, -9]}], "reacts_to_robot": False})
    env = SocialNavEnv("empty", body={"library": str(lib), "fps": 30.0, "window": 12}, **towards)
    obs, _ = env.reset(seed=0)
    hips = obs["gaits"][0, :, J["left_hip"]] - obs["gaits"][0, :, J["right_hip"]]     # gait axes, robot frame
    forward = np.stack([-hips[:, 2], np.zeros(len(hips)), hips[:, 0]], axis=1)       # left hip 90 deg CCW of forward
    forward /= np.linalg.norm(forward, axis=1, keepdims=True)
    np.testing.assert_allclose(forward, np.tile([0.0, 0.0, -1.0], (12, 1)), atol=1e-3)


def test_check_env_passes_with_bodies_and_the_crowd_walks_as_without(tmp_path):
    lib = str(write_library(tmp_path / "lib.npz", [hand_gait(), hand_gait(heading_deg=90, speed=0.9)]))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gymnasium.make(ENV_ID, scenario="open_space", body={"library": lib}, lidar={"beams": 64}).unwrapped)
    assert [str(w.message) for w in caught] == []
    paths = []
    for body in ({}, {"body": {"library": lib}}):
        env = SocialNavEnv("open_space", **body)
        env.reset(seed=3)
        paths.append([env.step(np.array([0.5, 0.2]))[4]["people_xy"] for _ in range(20)])
    np.testing.assert_array_equal(paths[0], paths[1])
    assert "gaits" not in SocialNavEnv("open_space").observation_space.spaces       # off by default


def test_a_bad_library_names_the_path_and_the_array(tmp_path):
    missing = tmp_path / "none.npz"
    with pytest.raises(FileNotFoundError, match=f"{missing}: file: gait library not found"):
        load_library(missing)
    with pytest.raises(FileNotFoundError, match="none.npz"):
        SocialNavEnv("empty", body={"library": str(missing)})
    np.savez(tmp_path / "nogaits.npz", poses=np.zeros((1, 60, 16, 3)))
    with pytest.raises(ValueError, match="nogaits.npz: file: no 'gaits' array"):
        load_library(tmp_path / "nogaits.npz")
    write_library(tmp_path / "joints.npz", np.zeros((1, 60, 17, 3)))
    with pytest.raises(ValueError, match=r"joints.npz: gaits: expected shape \(N, T, 16, C\) with C = 2 or 3, got \(1, 60, 17, 3\)"):
        load_library(tmp_path / "joints.npz")
    write_library(tmp_path / "flat.npz", np.zeros((1, 60, 16, 2)))       # a 2D gait file: no bodies from it
    with pytest.raises(ValueError, match=r"flat.npz: gaits: must be \(N >= 1, T >= 2, 16, 3\).*\[1, 60, 16, 2\]"):
        load_library(tmp_path / "flat.npz")
    write_library(tmp_path / "mask.npz", [hand_gait()], mask=np.ones((1, 120, 15), bool))
    with pytest.raises(ValueError, match=r"mask.npz: mask: expected shape \(1, 120, 16\), got \(1, 120, 15\)"):
        load_library(tmp_path / "mask.npz")
    write_library(tmp_path / "still.npz", [hand_gait(), hand_gait(speed=0.0)])
    with pytest.raises(ValueError, match=r"still.npz: gaits\[1\]: the root does not travel"):
        load_library(tmp_path / "still.npz")
    (tmp_path / "text.npz").write_text("gaits")
    with pytest.raises(ValueError, match="text.npz: file: not a readable .npz file"):
        load_library(tmp_path / "text.npz")
    with pytest.raises(ValueError, match="body.library must be a path"):
        load_scenario("empty", body={"library": 3})
    with pytest.raises(ValueError, match="body.window must be positive"):
        load_scenario("empty", body={"window": 0})


MANIFEST = {"artifact": "intent", "C": 3, "T_obs": 30, "T_pred": 30, "fps": 30.0,
            "skeleton": {"joints": list(CANONICAL_JOINTS)}}


def test_an_artifact_that_does_not_fit_the_worlds_bodies_fails_naming_the_field():
    assert check_fit(MANIFEST, "intent.pt", 30.0, 30) == 30
    assert check_fit({**MANIFEST, "fps": 15.0}, "intent.pt", 30.0, None) == 59   # resampling covers another rate
    assert check_fit({**MANIFEST, "fps": 60.0, "T_obs": 30}, "intent.pt", 30.0, 30) == 30
    with pytest.raises(ValueError, match="intent.pt: the consumer needs C = 3, the artifact has C = 2"):
        check_fit({**MANIFEST, "C": 2}, "intent.pt", 30.0, 30)
    with pytest.raises(ValueError, match="the consumer needs artifact = 'intent'"):
        check_fit({**MANIFEST, "artifact": "forecaster"}, "intent.pt", 30.0, 30)
    swapped = list(CANONICAL_JOINTS)
    swapped[10], swapped[13] = swapped[13], swapped[10]
    with pytest.raises(ValueError, match="manifest field skeleton.joints .* index 10 \\('right_hip' vs 'left_hip'\\)"):
        check_fit({**MANIFEST, "skeleton": {"joints": swapped}}, "intent.pt", 30.0, 30)
    with pytest.raises(ValueError, match="skeleton.joints .* 15 joints vs the world's 16"):
        check_fit({**MANIFEST, "skeleton": {"joints": swapped[:15]}}, "intent.pt", 30.0, 30)
    with pytest.raises(ValueError, match="manifest field fps must be a positive frame rate"):
        check_fit({**MANIFEST, "fps": None}, "intent.pt", 30.0, 30)
    with pytest.raises(ValueError, match="needs T_obs = 30 frames at 30 fps .* gives 20 .* body.window must be at least 30"):
        check_fit(MANIFEST, "intent.pt", 30.0, 20)
    with pytest.raises(ValueError, match="needs T_obs = 60 frames at 60 fps .*gives 59"):   # 1 s at 60 fps: 29/30 s
        check_fit({**MANIFEST, "fps": 60.0, "T_obs": 60}, "intent.pt", 30.0, 30)
    with pytest.raises(ValueError, match="body.library is null"):
        IntentModel.for_world("intent.pt", load_scenario("empty"))


def test_bodies_on_a_replayed_crowd_start_where_each_newcomer_appears(tmp_path):
    # ped 2 appears at 0.4 s, 2 m ahead of the robot, walking +y at 1 m/s; its slot is empty before
    from gymnasium.utils.env_checker import check_env

    csv = tmp_path / "tiny.csv"
    csv.write_text("frame,ped,x,y\n0,1,-3,3\n30,1,-3,4\n10,2,2,0.5\n30,2,2,1.3\n")
    lib = write_library(tmp_path / "lib.npz", [hand_gait()])
    env = SocialNavEnv("empty", robot={"start": [0, 0], "goal": [4, 0], "jitter": 0.0}, max_steps=12,
                       crowd={"replay": {"file": str(csv)}}, body={"library": str(lib), "fps": FPS, "window": 6})
    obs, info = env.reset(seed=0)
    assert np.isfinite(info["people_gaits"]).all() and not obs["pedestrians_visible"][1]
    for _ in range(4):
        obs, *_, info = env.step([0.0, 0.0])
    assert obs["pedestrians_visible"].tolist() == [0, 1] and env.observation_space.contains(obs)
    # the newcomer's window (robot frame = world here) is where it appeared, as its position window is
    # (first position held), not dragged in from the slot's old place at the origin
    np.testing.assert_allclose(gait_to_plane(obs["gaits"][1, :, 0]), np.tile([2.0, 0.5], (6, 1)), atol=0.05)
    for _ in range(3):
        obs, *_, info = env.step([0.0, 0.0])
    root = gait_to_plane(obs["gaits"][1, :, 0])
    np.testing.assert_allclose(root[-1], info["people_xy"][1], atol=0.05)    # then it walks along +y
    assert root[-1, 1] > root[0, 1] + 0.15 and np.isfinite(info["people_gaits"]).all()
    check_env(env, skip_render_check=True)
