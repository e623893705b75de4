"""intent.pt in the loop: loaded through the contract, all pedestrians in one call, resampled from
the world's rate anchored at the newest frame, outputs in the world's terms; an artifact that does
not fit the world fails at load naming the field."""
import numpy as np
import pytest

from ewarenet import contract
from ewarenet.navigation import comfort as cs
from ewarenet.navigation.intent import IntentModel, constant_velocity, gait_to_plane, plane_to_gait
# tiny untrained ecn.pt / forecaster.pt / intent.pt (T_obs 8, 30 fps), as the export writes them
from tests.test_contract_loader import export_dir  # noqa: F401


def walking_windows(n: int, frames: int, fps: float, seed: int = 0) -> np.ndarray:
    """n stick figures walking straight lines on the ground plane (each joint a fixed offset from the root)."""
    rng = np.random.default_rng(seed)
    pose = rng.normal(0, 0.2, (16, 3)) + [0, 1.0, 0]
    start, vel = rng.uniform(-3, 3, (n, 2)), rng.uniform(-1.2, 1.2, (n, 2))
    t = np.arange(frames) / fps
    root = plane_to_gait(start[:, None] + t[None, :, None] * vel[:, None], 0.0)     # (n, frames, 3)
    return (root[:, :, None] + pose).astype(np.float32)


def test_plane_and_gait_frames_round_trip_counter_clockwise():
    xy = np.array([[1.0, 2.0], [-3.0, 0.5]])
    np.testing.assert_allclose(gait_to_plane(plane_to_gait(xy, 1.7)), xy)
    # the camera's axes (NTU's Kinect space): z ahead, x left. A walker at heading 0 faces -z, at
    # the camera: on the robot's plane that is -X. Turned by +90 degrees about +y it faces -x: -Y,
    # and the plane's turn from -X to -Y is +90 degrees too (counter-clockwise seen from above)
    assert gait_to_plane(np.array([0.0, 0.0, -1.0])).tolist() == [-1.0, 0.0]
    assert gait_to_plane(np.array([-1.0, 0.0, 0.0])).tolist() == [0.0, -1.0]


def test_constant_velocity_continues_the_mean_velocity():
    history = np.array([[[0.0, 0.0], [0.1, 0.0], [0.3, 0.1], [0.3, 0.3]]])   # mean velocity (1, 1) m/s at dt 0.1
    np.testing.assert_allclose(constant_velocity(history, 0.1, 3), [[[0.4, 0.4], [0.5, 0.5], [0.6, 0.6]]])
    np.testing.assert_allclose(constant_velocity(history, 0.1, 2, step_dt=0.5), [[[0.8, 0.8], [1.3, 1.3]]])
    with pytest.raises(ValueError, match="history must be"):
        constant_velocity(history[:, :1], 0.1, 3)


@pytest.mark.slow        # the fixture exports three artifacts (about 10 s on a loaded 2-core machine)
def test_one_batched_call_matches_the_artifact_fed_by_hand(export_dir):  # noqa: F811
    model = IntentModel(export_dir / "intent.pt", fps=10.0, window=5)
    gaits = walking_windows(7, 5, 10.0)
    pred = model.predict(gaits)
    assert pred.future.shape == (7, 4, 16, 3) and pred.future_xy.shape == (7, 4, 2) and pred.dt == pytest.approx(1 / 30)
    # by hand: the newest 8 frames at 30 fps end at the window's newest frame
    t = (np.arange(8) - 7) / 30 + 0.4                               # seconds; the window spans 0 .. 0.4 s
    i0 = np.floor(t * 10).astype(int)
    w = (t * 10 - i0)[:, None, None]
    fed = (1 - w) * gaits[:, i0] + w * gaits[:, np.minimum(i0 + 1, 4)]
    art = contract.load(export_dir / "intent.pt")
    want = art.predict(fed.astype(np.float32), mask=np.ones(fed.shape[:3], bool))
    np.testing.assert_allclose(pred.future, want["future"], atol=1e-5)
    np.testing.assert_allclose(pred.emotion_probs, want["emotion_probs"], atol=1e-6)
    np.testing.assert_allclose(pred.future_xy, gait_to_plane(want["future"][:, :, 0]), atol=1e-5)
    # one pedestrian alone gets what it got in the batch
    single = model.predict(gaits[3:4])
    np.testing.assert_allclose(single.future[0], pred.future[3], atol=1e-5)


@pytest.mark.slow
def test_comfort_spaces_on_the_predicted_futures(export_dir):  # noqa: F811
    pred = IntentModel(export_dir / "intent.pt", fps=10.0, window=5).predict(walking_windows(4, 5, 10.0))
    present = gait_to_plane(np.zeros((4, 3)))
    positions, heading, C = pred.comfort(present)
    assert positions.shape == (4, 5, 2) and heading.shape == (4, 1) and C.shape == (4, 1)
    np.testing.assert_allclose(C[:, 0], cs.comfort_multiplier(pred.emotion_probs, pred.view_group_probs))
    d = pred.future_xy[:, -1] - present
    np.testing.assert_allclose(heading[:, 0], np.arctan2(d[:, 1], d[:, 0]))
    assert cs.comfort_field(np.zeros((3, 2)), positions, heading, C).shape == (4, 5, 3)


@pytest.mark.slow
def test_an_artifact_that_does_not_fit_the_world_fails_at_load(export_dir, tmp_path):  # noqa: F811
    assert IntentModel(export_dir / "intent.pt", fps=10.0).window == 4       # the shortest: 0.3 s, 10 frames at 30 fps
    with pytest.raises(ValueError, match="needs T_obs = 8 frames at 30 fps .* gives 7"):
        IntentModel(export_dir / "intent.pt", fps=10.0, window=3)          # 0.2 s: 7 frames at 30 fps
    with pytest.raises(ValueError, match="the consumer needs artifact = 'intent', the artifact has artifact = 'ecn'"):
        IntentModel(export_dir / "ecn.pt", fps=10.0, window=5)
    with pytest.raises(FileNotFoundError, match="no artifact at"):
        IntentModel(tmp_path / "intent.pt", fps=10.0, window=5)
    with pytest.raises(ValueError, match="gait windows must be \\(N, 5, 16, 3\\)"):
        IntentModel(export_dir / "intent.pt", fps=10.0, window=5).predict(np.zeros((2, 4, 16, 3)))


@pytest.mark.slow
def test_the_benchmark_runs_intent_in_the_loop(export_dir, tmp_path):  # noqa: F811
    from tests.test_benchmarks import NUM, assert_measured, run_benchmark

    from ewarenet.export.gait_library import write_gait_library

    library = write_gait_library(tmp_path / "gaits.npz", fps=30.0, seed=0)
    out = run_benchmark("bench_nav.py", "--artifact", str(export_dir / "intent.pt"), "--library", str(library),
                        cwd=tmp_path)
    assert_measured(out, [rf"n = 10, bodies\s+{NUM}", rf"n = 10, bodies \+ intent.pt\s+{NUM}",
                          rf"n = 50, bodies \+ intent.pt\s+[\d.,]+\s+{NUM}"])
