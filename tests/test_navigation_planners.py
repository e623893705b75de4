"""The planners without learning: each arrives in the empty world; RRT and PRM go round a wall the
go-to-goal baseline drives into; pure pursuit stays within the robot's limits; the social-force
robot gives a crossing pedestrian more room than go-to-goal; the people seen come back in world
coordinates; seeded OMPL episodes repeat."""
import gymnasium
import numpy as np
import pytest

import ewarenet.navigation as nav
from ewarenet.navigation.planners import GoToGoal, observed_people, run_episode
from ewarenet.navigation.pursuit import PurePursuit
from ewarenet.navigation.reactive import SocialForceRobot

STRAIGHT = {"start": [-4, 0], "goal": [4, 0], "jitter": 0.0}
# a 1 m x 2 m block square across the straight line from start to goal
WALL = dict(scenario="empty", obstacles=[[[-0.5, -1.0], [0.5, -1.0], [0.5, 1.0], [-0.5, 1.0]]], robot=STRAIGHT)
# one neutral pedestrian walking north across the robot's line, timed to meet it at the origin, and
# blind to the robot (it does not step aside: whatever room there is, the robot made)
CROSSING = dict(scenario="empty", robot=STRAIGHT, reaction={"rate": 0.0},
                crowd={"n": 1, "speed_jitter": 0.0, "reacts_to_robot": False,
                       "emotions": {"happy": 0, "sad": 0, "angry": 0, "neutral": 1},
                       "flows": [{"start": [-0.05, -4.85, 0.05, -4.75], "goal": [-0.05, 5.8, 0.05, 5.9]}]})


def make(**kw):
    return gymnasium.make(nav.ENV_ID, **kw).unwrapped


def sampling_planners():
    pytest.importorskip("ompl")
    from ewarenet.navigation.sampling_based import PRMPlanner, RRTPlanner
    return {"rrt": RRTPlanner(), "prm": PRMPlanner(milestones=200)}


@pytest.mark.parametrize("name", ["go_to_goal", "social_force", "rrt", "prm"])
def test_every_planner_arrives_in_the_empty_world(name):
    planner = {"go_to_goal": GoToGoal, "social_force": SocialForceRobot}.get(name)
    planner = planner() if planner else sampling_planners()[name]
    env = make(scenario="empty")
    for seed in (0, 1):
        episode, _ = run_episode(env, planner, seed=seed)
        assert episode.outcome == "success", (name, seed)
        assert len(episode.robot_xy) - 1 < env.scenario.max_steps


def test_rrt_and_prm_go_round_the_wall_go_to_goal_drives_into():
    env = make(**WALL)
    assert run_episode(env, GoToGoal(), seed=0)[0].outcome == "collision_obstacle"
    for name, planner in sampling_planners().items():
        episode, _ = run_episode(env, planner, seed=0)
        assert episode.outcome == "success", name
        assert np.abs(episode.robot_xy[:, 1]).max() > 1.0, name         # it went round the block's end
        assert planner.stats["plans"] >= 2 and planner.stats["failures"] == 0, name


def test_seeded_rrt_and_prm_episodes_repeat():
    env = make(scenario="crossing")
    for name, planner in sampling_planners().items():
        a, _ = run_episode(env, planner, seed=5)
        b, _ = run_episode(env, planner, seed=5)
        np.testing.assert_array_equal(a.robot_xy, b.robot_xy, err_msg=name)
        assert planner.stats["plans"] > 5, name                      # replanned around the people on the way


def test_sampling_planners_reject_bad_settings():
    pytest.importorskip("ompl")
    from ewarenet.navigation.sampling_based import PRMPlanner, RRTPlanner
    with pytest.raises(ValueError, match="RRTPlanner: time_budget must be positive"):
        RRTPlanner(time_budget=0)
    with pytest.raises(ValueError, match="PRMPlanner: milestones"):
        PRMPlanner(milestones=1)


def test_pure_pursuit_stays_within_the_limits_and_steers_to_the_carrot():
    rng = np.random.default_rng(0)
    pursuit = PurePursuit(lookahead=0.6, v_max=0.8, w_max=0.5)
    assert np.array_equal(pursuit.act([0, 0], 0.0), [0, 0])               # no path: stand still
    for _ in range(300):
        pursuit.set_path(np.cumsum(rng.normal(0, 1, (rng.integers(1, 6), 2)), axis=0))
        v, w = pursuit.act(rng.normal(0, 2, 2), rng.uniform(-np.pi, np.pi))
        assert 0 <= v <= 0.8 + 1e-6 and abs(w) <= 0.5 + 1e-6
    pursuit.set_path([[0, 0], [5, 0]])
    np.testing.assert_allclose(pursuit.act([0, 0], 0.0), [0.8, 0.0])      # straight ahead: full speed
    np.testing.assert_allclose(pursuit.carrot(np.array([1.0, 0.3])), [1.6, 0.0])
    v, w = pursuit.act([1, 0.3], 0.0)                                      # right of it: turns right
    assert 0 < v <= 0.8 and w < 0
    np.testing.assert_allclose(pursuit.act([1, 0.1], np.pi), [0.0, 0.5], atol=1e-6)  # behind: turn in place


def test_the_social_force_robot_gives_a_crossing_pedestrian_more_room_than_go_to_goal():
    env = make(**CROSSING)
    gap = {}
    for name, planner in (("go_to_goal", GoToGoal()), ("social_force", SocialForceRobot())):
        episode, _ = run_episode(env, planner, seed=0)
        gap[name] = np.hypot(*(episode.people_xy[:, 0] - episode.robot_xy).T).min()
        gap[name + "_outcome"] = episode.outcome
    assert gap["go_to_goal_outcome"] == "collision_person"
    assert gap["social_force_outcome"] == "success"
    assert gap["social_force"] > gap["go_to_goal"] + 0.2


def test_observed_people_are_the_visible_pedestrians_in_world_coordinates():
    env = make(scenario="crossing")
    obs, info = env.reset(seed=2)
    for _ in range(15):
        obs, *_, info = env.step([0.5, 0.3])
    seen = obs["pedestrians_visible"].astype(bool)
    assert 0 < seen.sum() < len(seen)
    world = observed_people(obs, info)
    assert world.shape == (seen.sum(), env.scenario.observation.history, 2)
    np.testing.assert_allclose(world[:, -1], info["people_xy"][seen], atol=1e-4)   # float32 observation
    np.testing.assert_allclose(world, info["people_history"][seen], atol=1e-4)


def test_sampling_planners_never_crash_from_impossible_poses():
    """Robot or goal inside an obstacle or off the arena: no path, an action within limits."""
    env = make(scenario="obstacles")
    rng = np.random.default_rng(0)
    for name, planner in sampling_planners().items():
        obs, info = env.reset(seed=0)
        planner.reset(env)
        failures = 0
        for k in range(20):
            pose = dict(info, robot_xy=rng.uniform(-9, 9, 2), robot_heading=rng.uniform(-np.pi, np.pi))
            pose["goal_xy"] = np.array([0.0, 0.0]) if k % 2 else rng.uniform(-9, 9, 2)   # (0, 0): in the wall
            planner.since = np.inf                                                       # replan now
            v, w = planner.act(obs, pose)
            assert 0 <= v <= 1 and abs(w) <= 1, name
        assert planner.stats["failures"] >= 10, name          # every other goal lies in the wall
