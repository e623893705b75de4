"""The curriculum advances on a high rolling success rate (logged, carried across a resume); the
reward terms' episode sums are logged."""
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.logger import configure

from ewarenet.navigation.policy.curriculum import CurriculumCallback, RewardTermsCallback
from ewarenet.navigation.policy.features import policy_kwargs
from ewarenet.navigation.policy.vec_env import make_vec_env

STAGES = ["policy_empty", "policy_obstacles", "policy_crowd"]


def attached(callback, tmp_path, n_envs=2):
    env = make_vec_env("crowdmove", STAGES[0], n_envs, seed=0)
    model = PPO("MultiInputPolicy", env, policy_kwargs=policy_kwargs("crowdmove", lidar_channels=(4, 2)), n_steps=8,
                batch_size=8, device="cpu")
    model.set_logger(configure(str(tmp_path), ["csv"]))
    callback.init_callback(model)
    return model, env


def feed(callback, dones, infos):
    callback.update_locals({"dones": np.array(dones), "infos": infos})
    callback.on_step()


def test_the_curriculum_advances_when_the_success_rate_exceeds_the_threshold(tmp_path, capsys):
    cb = CurriculumCallback(STAGES, threshold=0.7, window=4)
    model, env = attached(cb, tmp_path)
    ok, fail = {"outcome": "success"}, {"outcome": "collision_person"}
    for pair in [(ok, fail), (ok, ok)]:                 # 3 of 4: 75 % > 70 %, after the window is full
        feed(cb, [True, True], list(pair))
    assert cb.stage == 1 and "stage 1 (policy_obstacles)" in capsys.readouterr().out
    assert model.logger.name_to_value["curriculum/stage"] == 1
    assert env.venv.env_method("set_scenario", STAGES[1]) == [False, False]      # already pending
    for _ in range(2):                                   # the new stage counts afresh: 2 episodes are not a window
        feed(cb, [True, True], [ok, ok])
    assert cb.stage == 2
    for _ in range(4):                                   # the last stage stays
        feed(cb, [True, True], [ok, ok])
    assert cb.stage == 2 and [h["stage"] for h in cb.history] == [1, 2]
    resumed = CurriculumCallback(STAGES, threshold=0.7, window=4)
    resumed.load_state_dict(cb.state_dict())
    assert resumed.stage == 2 and resumed.history == cb.history
    with pytest.raises(ValueError, match="stage 5 is outside"):
        resumed.load_state_dict({"stage": 5})


def test_a_low_success_rate_stays(tmp_path):
    cb = CurriculumCallback(STAGES, threshold=0.8, window=4)
    attached(cb, tmp_path)
    for _ in range(10):
        feed(cb, [True, False], [{"outcome": "success"}, {"outcome": None}])
        feed(cb, [True, False], [{"outcome": "timeout"}, {"outcome": None}])
    assert cb.stage == 0 and cb.success_rate == 0.5


def test_reward_terms_are_summed_per_episode_and_logged(tmp_path):
    cb = RewardTermsCallback()
    model, _ = attached(cb, tmp_path)
    step = lambda g, c=0.0, t=0.0, e=0.0, n=0: {"reward_terms": {"goal": g, "collision": c, "turn": t, "emotion": e},
                                                 "emotion_turns": n}
    feed(cb, [False, False], [step(1.0), step(0.5, e=-2.5, n=1)])
    feed(cb, [True, False], [step(15.0, t=-0.1), step(0.5)])
    feed(cb, [False, True], [step(2.0), step(0.2, c=-15.0)])
    cb.on_rollout_end()
    v = model.logger.name_to_value
    # episode sums: env 0 (16, 0, -0.1, 0); env 1 (1.2, -15, 0, -2.5), 1 turn
    assert v["reward/goal"] == pytest.approx(8.6) and v["reward/collision"] == pytest.approx(-7.5)
    assert v["reward/turn"] == pytest.approx(-0.05) and v["reward/emotion"] == pytest.approx(-1.25)
    assert v["reward/emotion_turns"] == pytest.approx(0.5) and "reward/comfort" not in v    # off: not logged
    with_comfort = step(1.0)
    with_comfort["reward_terms"]["comfort"] = -0.1
    feed(cb, [True, True], [with_comfort, with_comfort])
    cb.on_rollout_end()
    assert model.logger.name_to_value["reward/comfort"] == pytest.approx(-0.1)
