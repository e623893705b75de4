"""The vectorised policy environment: one intent call per control step for the visible pedestrians
of all worlds (terminal observations included), observations inside the policy's space, seeded
repeatability, scenario switching between episodes, and the CrowdMove variant without a model."""
import numpy as np
import pytest

from ewarenet.navigation.policy.vec_env import _MakeWorld, make_vec_env, set_scenario, unwrap_policy_env
from ewarenet.navigation.policy.world_wrappers import ScenarioSwitch
from tests.policy_fakes import CountingIntent, gait_library
from tests.test_contract_loader import export_dir  # noqa: F401  (tiny intent.pt, T_obs 8, T_pred 4, 30 fps)

# every pedestrian always visible: 360 degrees, 30 m
SEE_ALL = {"lidar": {"fov_deg": 360.0, "range": 30.0}}


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    return gait_library(tmp_path_factory.mktemp("gaits") / "gaits.npz")


def check_in_space(env, obs):
    for key, space in env.observation_space.spaces.items():
        assert obs[key].shape == (env.num_envs, *space.shape) and obs[key].dtype == np.float32, key
        assert (obs[key] >= space.low - 1e-6).all() and (obs[key] <= space.high + 1e-6).all(), key


def test_one_intent_call_per_step_for_all_worlds(library):
    intent = CountingIntent()
    env = make_vec_env("ewarenet", "policy_crowd", 3, seed=0, intent=intent, library=library,
                       world_overrides={**SEE_ALL, "max_steps": 4})
    obs = env.reset()
    assert intent.calls == 1 and intent.batch_sizes == [18]          # 3 worlds x 6 pedestrians, in one batch
    check_in_space(env, obs)
    assert obs["gaits_mask"].tolist() == [[1, 1, 1, 1]] * 3 and obs["gaits"].max() > 0.5
    rng = np.random.default_rng(0)
    ended = 0
    for step in range(1, 10):
        obs, rewards, dones, infos = env.step(rng.uniform(-1, 1, (3, 2)).astype(np.float32))
        assert intent.calls == step + 1                               # once per step, whatever ended
        assert intent.batch_sizes[-1] == 6 * (3 + dones.sum())        # the terminal observations in the same batch
        check_in_space(env, obs)
        for i in np.flatnonzero(dones):
            term = infos[i]["terminal_observation"]
            assert set(term) == set(env.observation_space.spaces)
            assert term["gaits"].shape == (4, 3, 16, 16) and term["scans"].shape == (3, 512)
            ended += 1
        assert {"goal", "collision", "turn", "emotion"} == set(infos[0]["reward_terms"])
        for i in np.flatnonzero(~dones):                              # the goal in polar form: its distance first
            assert obs["goal"][i, 0] == pytest.approx(infos[i]["distance_to_goal"], rel=1e-5)
    assert ended >= 3 and unwrap_policy_env(env).intent_calls == intent.calls


def test_scans_are_comfort_shaped_only_for_ewarenet(library):
    a = make_vec_env("ewarenet", "policy_crowd", 2, seed=1, intent=CountingIntent(), library=library)
    b = make_vec_env("crowdmove", "policy_crowd", 2, seed=1)
    oa, ob = a.reset(), b.reset()
    assert set(ob) == {"scans", "goal", "velocity", "position"}
    np.testing.assert_array_equal(oa["goal"], ob["goal"])            # the same worlds (bodies draw their own stream)
    assert (oa["scans"] <= ob["scans"] + 1e-6).all()
    for _ in range(5):
        act = np.zeros((2, 2), np.float32)
        oa, *_ = a.step(act)
        ob, *_ = b.step(act)
        assert (oa["scans"] <= ob["scans"] + 1e-6).all()
    assert b.venv.get_attr("scenario")[0].reward.emotion == 0.0       # CrowdMove trains without r_e
    assert a.venv.get_attr("scenario")[0].reward.emotion == -2.5
    assert a.venv.get_attr("scenario")[0].robot.goal_tolerance == 0.1


def test_seeded_runs_repeat_and_the_scenario_switches_between_episodes(library):
    def run():
        env = make_vec_env("ewarenet", ["policy_empty", "policy_crowd"], 2, seed=5, intent=CountingIntent(),
                           library=library, world_overrides={"max_steps": 3})
        out = [env.reset()["goal"].copy()]
        assert set_scenario(env, "policy_obstacles") is True and set_scenario(env, "policy_obstacles") is False
        names = []
        for _ in range(8):
            obs, _, dones, _ = env.step(np.zeros((2, 2), np.float32))
            out.append(obs["goal"].copy())
            names.append(env.venv.get_attr("scenario_name"))
        return out, names
    (a, names), (b, _) = run(), run()
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    assert names[0] == ["policy_empty", "policy_crowd"]               # the running episodes finish first
    assert names[-1] == ["policy_obstacles", "policy_obstacles"]


def test_a_scenario_with_another_lidar_or_no_model_is_refused(library):
    make = _MakeWorld({}, 16)
    switch = ScenarioSwitch(lambda name: make(name) if name != "narrow" else _MakeWorld({"lidar": {"beams": 64}}, 16)(
        "policy_empty"), "policy_empty")
    with pytest.raises(ValueError, match="scenario narrow: observation 'scans' has shape \\[3, 64\\]"):
        switch.set_scenario("narrow")
    wide = ScenarioSwitch(lambda name: _MakeWorld({"lidar": {"range": 9.0}} if name == "wide" else {}, 16)(
        "policy_empty"), "policy_empty")
    with pytest.raises(ValueError, match="scenario wide: lidar .* differs"):
        wide.set_scenario("wide")
    slow = ScenarioSwitch(lambda name: _MakeWorld({"dt": 0.2} if name == "slow" else {}, 16)("policy_empty"),
                          "policy_empty")
    with pytest.raises(ValueError, match="scenario slow: dt 0.2 differs"):
        slow.set_scenario("slow")
    with pytest.raises(FileNotFoundError, match="no scenario file"):
        set_scenario(make_vec_env("crowdmove", "policy_empty", 1, seed=0), "no_such_scenario")
    with pytest.raises(ValueError, match="needs an intent model"):
        make_vec_env("ewarenet", "policy_empty", 1, seed=0, library=library)
    with pytest.raises(FileNotFoundError, match="no gait library"):
        make_vec_env("ewarenet", "policy_empty", 1, seed=0, intent=CountingIntent(), library="missing.npz")
    with pytest.raises(ValueError, match="unknown policy"):
        make_vec_env("ppo", "policy_empty", 1, seed=0)


@pytest.mark.slow        # the fixture exports three tiny artifacts (about 10 s)
def test_the_vec_env_runs_the_real_artifact_once_per_step(export_dir, tmp_path):  # noqa: F811
    from ewarenet.navigation.intent import IntentModel

    gait_library(export_dir / "gait_library.npz")                # beside intent.pt: the default library
    model = IntentModel(export_dir / "intent.pt", fps=10.0)
    calls = []
    predict = model.predict
    model.predict = lambda gaits, mask=None: calls.append(len(gaits)) or predict(gaits, mask)
    env = make_vec_env("ewarenet", "policy_crowd", 2, seed=0, intent=model, world_overrides=SEE_ALL)
    assert env.venv.get_attr("scenario")[0].body.window == model.window == 4
    obs = env.reset()
    for _ in range(3):
        obs, *_ = env.step(np.zeros((2, 2), np.float32))
    assert calls == [12] * 4                                      # 2 worlds x 6 pedestrians, once per step
    check_in_space(env, obs)
    assert obs["gaits_mask"].sum() == 8 and obs["gaits"].std() > 0.05
