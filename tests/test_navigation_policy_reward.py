"""The world's reward split into the paper's four terms (info["reward_terms"]) on hand-made
situations, the terms summing to the reward exactly; start and goal drawn in two grid cells."""
import numpy as np
import pytest

from ewarenet.navigation.comfort import COMFORT_CM, EMOTIONS
from ewarenet.navigation.world import SocialNavEnv

STILL = {e: 1e-3 for e in EMOTIONS}        # pedestrians that (almost) stand still


def world(n=2, rate=1e9, tolerance=0.3):
    """The robot at the origin facing its goal 4 m ahead; ``n`` still pedestrians far away (moved by hand)."""
    crowd = {"n": n, "speed": STILL, "speed_jitter": 0.0, "reacts_to_robot": False,
             "flows": [{"start": [-5, 3, -3, 5], "goal": [3, 3, 5, 5]}]} if n else {"n": 0}
    env = SocialNavEnv("empty", robot={"start": [0, 0], "goal": [4, 0], "jitter": 0.0, "goal_tolerance": tolerance},
                       crowd=crowd, reaction={"rate": rate})
    env.reset(seed=0)
    if n:
        env.crowd.vel[:] = 0.0
    return env


def place(env, k, xy, emotion="happy"):
    env.crowd.pos[k] = xy
    env.emotion[k] = EMOTIONS.index(emotion)
    env.comfort = COMFORT_CM[env.emotion] / 100.0


def step(env, v, w):
    _, reward, terminated, truncated, info = env.step([v, w])
    t = info["reward_terms"]
    assert set(t) == {"goal", "collision", "turn", "emotion"}
    assert reward == t["goal"] + t["collision"] + t["turn"] + t["emotion"]          # exactly
    return t, info


def test_progress_gives_its_weight_times_the_decrease_in_distance():
    env = world(n=0)
    t, _ = step(env, 0.5, 0.0)                     # straight at the goal: 0.05 m closer
    assert t == pytest.approx({"goal": 2.5 * 0.05, "collision": 0.0, "turn": 0.0, "emotion": 0.0})
    before = env.goal - env.pos
    t, _ = step(env, 1.0, 0.6)                     # a curve: the actual decrease, no turn penalty at |w| <= 0.7
    assert t["goal"] == pytest.approx(2.5 * (np.hypot(*before) - np.hypot(*(env.goal - env.pos))))
    assert t["turn"] == 0.0


def test_arrival_gives_the_arrival_reward_alone():
    env = world(n=0, tolerance=0.1)
    env.pos = np.array([3.85, 0.0])
    t, info = step(env, 1.0, 0.0)                   # 0.05 m short: within xi = 0.1
    assert info["outcome"] == "success" and t == {"goal": 15.0, "collision": 0.0, "turn": 0.0, "emotion": 0.0}


@pytest.mark.parametrize("w, penalty", [(0.7, 0.0), (0.8, -0.08), (-1.0, -0.1)])
def test_turning_faster_than_0_7_costs_a_tenth_of_the_rate(w, penalty):
    t, _ = step(world(n=0), 0.3, w)
    assert t["turn"] == pytest.approx(penalty) and t["collision"] == 0.0


def test_a_collision_costs_15():
    env = world(rate=0.0)
    place(env, 0, [0.5, 0.0])                      # 0.5 m ahead: the discs (0.3 + 0.25) touch after the step
    t, info = step(env, 1.0, 0.0)
    assert info["outcome"] == "collision_person" and t["collision"] == -15.0
    assert t["goal"] == pytest.approx(2.5 * 0.1, abs=1e-9) and t["emotion"] == 0.0


def test_a_pedestrian_turning_negative_costs_2_5_once():
    env = world()
    place(env, 0, [0.0, 0.8], "happy")             # inside its 0.90 m comfort radius, not touching
    t, info = step(env, 0.0, 0.0)
    assert EMOTIONS[info["emotion"][0]] in ("sad", "angry") and info["emotion_turns"] == 1
    assert t["emotion"] == -2.5 and t["collision"] == 0.0 and t["goal"] == 0.0
    t, info = step(env, 0.0, 0.0)                  # still inside, but already negative: unchanged, no penalty
    assert t["emotion"] == 0.0 and info["emotion_turns"] == 0
    quiet = world(rate=0.0)                        # no reaction: the emotion stays, no penalty
    place(quiet, 0, [0.0, 0.8], "neutral")
    t, info = step(quiet, 0.0, 0.0)
    assert t["emotion"] == 0.0 and EMOTIONS[info["emotion"][0]] == "neutral"


def test_every_pedestrian_that_turns_is_charged():
    env = world(n=3)
    place(env, 0, [0.0, 0.8]), place(env, 1, [0.0, -0.8], "neutral"), place(env, 2, [-0.8, 0.0], "sad")
    t, info = step(env, 0.0, 0.0)                  # two turn; the sad one cannot turn negative
    assert info["emotion_turns"] == 2 and t["emotion"] == -5.0


def test_grid_start_and_goal_lie_in_two_different_cells():
    env = SocialNavEnv("policy_empty")
    g, (x0, y0, x1, y1) = env.scenario.robot.grid, env.scenario.arena
    assert g == 6
    cells = set()
    for seed in range(60):
        env.reset(seed=seed)
        a, b = (tuple(np.floor((p - [x0, y0]) / [(x1 - x0) / g, (y1 - y0) / g]).astype(int)) for p in (env.pos, env.goal))
        assert a != b and all(0 <= c < g for c in a + b)
        cells.add(a)
    assert len(cells) > 20                           # every part of the arena is used
    env.reset(seed=3)
    first = env.pos.copy(), env.goal.copy()
    env.reset(seed=3)
    np.testing.assert_array_equal(first[0], env.pos)
    with pytest.raises(ValueError, match="robot.grid must be 0"):
        SocialNavEnv("policy_empty", robot={"grid": 1})


def test_the_optional_comfort_term_is_off_by_default_and_reported_apart():
    env = world(rate=0.0)
    place(env, 0, [0.0, 0.8])
    t, _ = step(env, 0.0, 0.0)
    assert "comfort" not in t
    on = SocialNavEnv("empty", robot={"start": [0, 0], "goal": [4, 0], "jitter": 0.0},
                      crowd={"n": 2, "speed": STILL, "speed_jitter": 0.0, "reacts_to_robot": False,
                             "flows": [{"start": [-5, 3, -3, 5], "goal": [3, 3, 5, 5]}]},
                      reaction={"rate": 0.0}, reward={"comfort": -1.0})
    on.reset(seed=0)
    on.crowd.vel[:] = 0.0
    place(on, 0, [0.0, 0.8]), place(on, 1, [0.0, -2.0])      # one inside its comfort radius, one outside
    _, reward, *_, info = on.step([0.0, 0.0])
    t = info["reward_terms"]
    assert t["comfort"] == pytest.approx(-0.1) and t["emotion"] == 0.0     # -1 per second x 0.1 s x 1 pedestrian
    assert reward == t["goal"] + t["collision"] + t["turn"] + t["emotion"] + t["comfort"]
