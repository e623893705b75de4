"""The vectorised training environment: ``n_envs`` worlds in a stable-baselines3 ``VecEnv`` and, on
top, ``PolicyVecEnv`` (a ``VecEnvWrapper`` in the main process) that turns their observations into
the policy's (``observation.py``).

Once per control step ``PolicyVecEnv`` calls the intent model ONCE, for the visible pedestrians of
all environments together (and of the terminal observations of the environments whose episode
just ended, which PPO bootstraps from on truncation), splits the batch back per environment
(``predictors.IntentPredictor``'s anchoring, heading and ``C_i``) and builds each observation. The
model lives in the main process only, never pickled into workers: the worlds run in a
``DummyVecEnv`` (``vec="dummy"``, this 2-core machine) or a ``SubprocVecEnv`` with the forkserver
start method (``vec="subproc"``, many cores). The CrowdMove variant calls no model.

Each world: ``Monitor(ScenarioSwitch(WorldSlots(PolicyActions(SocialNavEnv))))``: PPO's actions in
[-1, 1]^2 (``actions.py``), a fixed number of pedestrian slots, and scenario switching between
episodes (``set_scenario``, what the curriculum calls).

World settings for the policy (``make_vec_env``; ``world_overrides`` win over them):
``robot.goal_tolerance = goal_tolerance`` (default the paper's xi = 0.1 m; the planners keep the
world's 0.3 m), EWareNet's worlds get bodies from ``library`` at the intent model's ``fps`` and
``window`` (as the benchmark builds them), CrowdMove's train without the emotion term
(``reward.emotion = 0``: the issue's baseline).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecEnv, VecEnvWrapper

from ewarenet.navigation.intent import IntentPrediction
from ewarenet.navigation.policy.actions import PolicyActions
from ewarenet.navigation.policy.observation import (POLICIES, ObservationConfig, comfort_scan, gait_images,
                                                    goal_input, policy_space)
from ewarenet.navigation.policy.world_wrappers import ScenarioSwitch, WorldSlots
from ewarenet.navigation.predictors import IntentPredictor
from ewarenet.navigation.scenario import _merge, load_scenario

GOAL_BOUND = 1000.0          # metres: the goal box's bound (any arena)
LOW_DIM = ("goal", "velocity", "position")


class _Rows:
    """A model stand-in that returns one environment's rows of the batched prediction, so that
    ``IntentPredictor`` turns them into a ``Forecast`` exactly as the planners get it."""

    def __init__(self, pred: IntentPrediction | None, T_pred: int, model_fps: float):
        self.pred, self.T_pred, self.model_fps = pred, T_pred, model_fps

    def predict(self, gaits, mask=None) -> IntentPrediction:
        return self.pred


class PolicyVecEnv(VecEnvWrapper):
    """``PolicyVecEnv(venv, policy, config, intent=None)``: ``venv``'s world observations -> the
    ``policy``'s; ``intent`` an ``IntentModel`` (EWareNet) or None (CrowdMove). ``intent_calls``
    counts the model's calls."""

    def __init__(self, venv: VecEnv, policy: str, config: ObservationConfig | None = None, intent=None):
        if policy not in POLICIES:
            raise ValueError(f"unknown policy {policy!r} (one of {', '.join(POLICIES)})")
        if policy == "ewarenet" and intent is None:
            raise ValueError("policy 'ewarenet' needs an intent model (intent=IntentModel(...)); "
                             "'crowdmove' runs without one")
        self.policy, self.config, self.intent = policy, config or ObservationConfig(), intent
        scenario = venv.get_attr("scenario", [0])[0]
        self.lidar, self.dt = scenario.lidar, float(scenario.dt)
        self.angles = self.lidar.angles()
        super().__init__(venv, observation_space=policy_space(policy, self.lidar, self.config, GOAL_BOUND))
        self.intent_calls = 0
        self._shaped = np.zeros((self.num_envs, 3, self.lidar.beams), np.float32)

    # --- the VecEnv interface -------------------------------------------------------------------
    def reset(self):
        raw = self.venv.reset()
        worlds = [_one(raw, i) for i in range(self.num_envs)]
        forecasts = self._forecasts(worlds)
        for i, (w, f) in enumerate(zip(worlds, forecasts)):
            self._shaped[i] = self._shape(w["scans"], f, None)
        return self._stack([self._build(w, f, self._shaped[i]) for i, (w, f) in enumerate(zip(worlds, forecasts))])

    def step_wait(self):
        raw, rewards, dones, infos = self.venv.step_wait()
        worlds = [_one(raw, i) for i in range(self.num_envs)]
        ended = [i for i in range(self.num_envs) if dones[i] and infos[i].get("terminal_observation") is not None]
        forecasts = self._forecasts(worlds + [infos[i]["terminal_observation"] for i in ended])
        for k, i in enumerate(ended):
            term, f = infos[i]["terminal_observation"], forecasts[self.num_envs + k]
            infos[i]["terminal_observation"] = self._build(term, f, self._shape(term["scans"], f, self._shaped[i]))
        for i in range(self.num_envs):       # a new episode starts its scan history afresh
            self._shaped[i] = self._shape(worlds[i]["scans"], forecasts[i], None if dones[i] else self._shaped[i])
        obs = self._stack([self._build(w, forecasts[i], self._shaped[i]) for i, w in enumerate(worlds)])
        return obs, rewards, dones, infos

    def set_scenario(self, scenario) -> bool:
        """Every world switches to ``scenario`` (a name, or a list: world i gets ``scenario[i % len]``)
        at its next reset; the lidar must stay the same. Returns whether any world will change."""
        names = _per_env(scenario, self.num_envs)
        return any([self.venv.env_method("set_scenario", name, indices=[i])[0] for i, name in enumerate(names)])

    # --- building ---------------------------------------------------------------------------------
    def _forecasts(self, worlds: list[dict]) -> list:
        """One intent call for the visible pedestrians of all ``worlds``; a ``Forecast`` each."""
        if self.intent is None:
            return [None] * len(worlds)
        seen = [np.flatnonzero(np.asarray(w["pedestrians_visible"]).astype(bool)) for w in worlds]
        counts = [len(s) for s in seen]
        pred = None
        if sum(counts):
            gaits = np.concatenate([np.asarray(w["gaits"], np.float32)[s] for w, s in zip(worlds, seen)])
            pred = self.intent.predict(gaits)
            self.intent_calls += 1
        out, start = [], 0
        for w, n in zip(worlds, counts):
            rows = None
            if n:
                part = slice(start, start + n)
                rows = IntentPrediction(pred.emotion_probs[part], pred.view_group_probs[part], pred.future[part],
                                        pred.future_xy[part], pred.dt)
            start += n
            predictor = IntentPredictor(_Rows(rows, self.intent.T_pred, self.intent.model_fps))
            predictor.dt_world = self.dt
            out.append(predictor.predict(w))
        return out

    def _shape(self, scans, forecast, history) -> np.ndarray:
        """The newest scan (comfort-shaped for EWareNet) pushed onto ``history`` (None: a new episode,
        the scan repeated as the world repeats its first)."""
        newest = np.asarray(scans, np.float32)[-1]
        if forecast is not None:
            newest = comfort_scan(newest, self.angles, forecast, self.config)
        if history is None:
            return np.repeat(newest[None], 3, axis=0)
        return np.concatenate([history[1:], newest[None]])

    def _build(self, world: dict, forecast, scans) -> dict:
        if self.policy == "crowdmove":
            scans = world["scans"]
        obs = {"scans": np.asarray(scans, np.float32).copy()}
        obs.update({k: np.asarray(world[k], np.float32) for k in LOW_DIM})
        obs["goal"] = goal_input(world["goal"], self.config.goal)
        if self.policy == "ewarenet":
            obs["gaits"], obs["gaits_mask"] = gait_images(world, forecast, self.config, self.intent.fps,
                                                          self.intent.model_fps, self.intent.T_pred)
        return obs

    def _stack(self, obs: list[dict]) -> dict:
        return {k: np.stack([o[k] for o in obs]) for k in self.observation_space.spaces}


def _one(raw: dict, i: int) -> dict:
    return {k: v[i] for k, v in raw.items()}


def _per_env(scenario, n: int) -> list[str]:
    names = [scenario] if isinstance(scenario, (str, Path)) else list(scenario)
    if not names:
        raise ValueError("no scenario given")
    return [str(names[i % len(names)]) for i in range(n)]


def unwrap_policy_env(vec_env) -> PolicyVecEnv:
    """The ``PolicyVecEnv`` inside ``vec_env`` (through any ``VecEnvWrapper`` such as VecNormalize)."""
    env = vec_env
    while not isinstance(env, PolicyVecEnv):
        if not hasattr(env, "venv"):
            raise TypeError(f"{type(vec_env).__name__} holds no PolicyVecEnv (build it with make_vec_env)")
        env = env.venv
    return env


def set_scenario(vec_env, scenario) -> bool:
    """Switch every world of ``vec_env`` (a ``make_vec_env`` result, possibly wrapped) to
    ``scenario`` (a name or a list) from its next episode on: the curriculum's hook. Returns
    whether any world will change."""
    return unwrap_policy_env(vec_env).set_scenario(scenario)


def world_settings(policy: str, intent=None, library=None, goal_tolerance: float | None = 0.1,
                   world_overrides: dict | None = None) -> dict:
    """The scenario overrides a policy's worlds get (see the module docstring)."""
    base: dict = {}
    if goal_tolerance is not None:
        base["robot"] = {"goal_tolerance": float(goal_tolerance)}
    if policy == "ewarenet":
        if library is None:
            library = Path(intent.artifact.path).parent / "gait_library.npz" if hasattr(intent, "artifact") else None
        if library is None or not Path(library).is_file():
            raise FileNotFoundError(f"policy 'ewarenet': no gait library at {library} (library=: a .npz gait file, "
                                    "e.g. the export's gait_library.npz beside intent.pt)")
        base["body"] = {"library": str(library), "fps": float(intent.fps), "window": int(intent.window)}
    elif policy == "crowdmove":
        base["reward"] = {"emotion": 0.0}
    return _merge(base, world_overrides or {})


class _MakeWorld:
    """A picklable world factory (SubprocVecEnv sends it to the workers)."""

    def __init__(self, overrides: dict, slots: int):
        self.overrides, self.slots = overrides, slots

    def __call__(self, scenario: str):
        from ewarenet.navigation.world import SocialNavEnv
        return WorldSlots(PolicyActions(SocialNavEnv(load_scenario(scenario, **self.overrides))), self.slots)


class _MakeEnv:
    def __init__(self, make_world: _MakeWorld, scenario: str):
        self.make_world, self.scenario = make_world, scenario

    def __call__(self):
        return Monitor(ScenarioSwitch(self.make_world, self.scenario), info_keywords=("outcome",))


def make_vec_env(policy: str, scenario, n_envs: int, seed: int, intent=None, library=None,
                 image_size=(16, 16), pedestrians: int = 4, world_overrides: dict | None = None,
                 vec: str = "dummy", goal_tolerance: float | None = 0.1, slots: int = 16,
                 observation: dict | None = None) -> PolicyVecEnv:
    """``n_envs`` worlds of ``scenario`` (a name or a list, world i gets ``scenario[i % len]``) for
    ``policy`` ("ewarenet" | "crowdmove"), seeded ``seed + i``. ``intent`` an ``IntentModel``
    (EWareNet), ``library`` the bodies' gait file (default: ``gait_library.npz`` beside the
    artifact), ``image_size`` / ``pedestrians`` f_traj's, ``observation`` further
    ``ObservationConfig`` fields, ``slots`` the pedestrian slots kept per world, ``vec`` "dummy" or
    "subproc" (forkserver)."""
    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r} (one of {', '.join(POLICIES)})")
    if n_envs < 1:
        raise ValueError(f"n_envs must be >= 1, got {n_envs}")
    if policy == "ewarenet" and intent is None:
        raise ValueError("policy 'ewarenet' needs an intent model (intent=IntentModel(...)); 'crowdmove' runs without one")
    cfg = ObservationConfig(pedestrians=int(pedestrians), image_size=tuple(int(s) for s in image_size),
                            **(observation or {}))
    make_world = _MakeWorld(world_settings(policy, intent, library, goal_tolerance, world_overrides), slots)
    fns = [_MakeEnv(make_world, name) for name in _per_env(scenario, n_envs)]
    if vec == "dummy":
        venv = DummyVecEnv(fns)
    elif vec == "subproc":
        venv = SubprocVecEnv(fns, start_method="forkserver")
    else:
        raise ValueError(f"vec must be 'dummy' or 'subproc', got {vec!r}")
    venv.seed(int(seed))
    return PolicyVecEnv(venv, policy, cfg, intent if policy == "ewarenet" else None)
