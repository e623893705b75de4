"""PPO's actions in [-1, 1]^2 to the robot's [v, w]: clipped, then v = (a0 + 1) / 2 v_max, w = a1 w_max."""
import numpy as np
import pytest

from ewarenet.navigation.policy.actions import PolicyActions, to_world
from ewarenet.navigation.world import SocialNavEnv


def test_the_mapping_ends_and_middle():
    a = np.array([[-1, -1], [1, 1], [0, 0], [0.5, -0.25]])
    np.testing.assert_allclose(to_world(a, 1.0, 1.0), [[0, -1], [1, 1], [0.5, 0], [0.75, -0.25]])
    np.testing.assert_allclose(to_world(a, 2.0, 0.5), [[0, -0.5], [2, 0.5], [1, 0], [1.5, -0.125]])


def test_out_of_range_actions_are_clipped_not_squashed():
    np.testing.assert_allclose(to_world([[3.0, -7.0], [-2.0, 1.5]], 1.0, 1.0), [[1.0, -1.0], [0.0, 1.0]])
    np.testing.assert_allclose(to_world([0.9, 0.9], 1.0, 1.0), [0.95, 0.9])       # inside: untouched, affine


def test_the_wrapper_drives_the_world_with_its_limits():
    env = PolicyActions(SocialNavEnv("empty", robot={"start": [0, 0], "goal": [4, 0], "jitter": 0.0,
                                                     "v_max": 0.8, "w_max": 0.5}))
    assert env.action_space.low.tolist() == [-1, -1] and env.action_space.high.tolist() == [1, 1]
    env.reset(seed=0)
    obs, *_ = env.step(np.array([1.0, -5.0], np.float32))
    assert obs["velocity"].tolist() == pytest.approx([0.8, -0.5])
    obs, *_ = env.step(np.array([-1.0, 0.5], np.float32))
    assert obs["velocity"].tolist() == pytest.approx([0.0, 0.25])


def test_each_training_world_passes_gymnasiums_checker():
    import warnings

    from gymnasium.utils.env_checker import check_env

    from ewarenet.navigation.policy.vec_env import _MakeWorld
    from ewarenet.navigation.policy.world_wrappers import ScenarioSwitch

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(ScenarioSwitch(_MakeWorld({}, 16), "policy_crowd"))
    # what remains: the checker's notes on wrappers and render modes, nothing about the spaces or values
    assert [str(w.message) for w in caught if "different from the unwrapped" not in str(w.message)
            and "render modes" not in str(w.message)] == []
