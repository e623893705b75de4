"""The trained PPO policy as a planner (method kind ``learned``: ``ppo_ewarenet``, ``ppo_crowdmove``).

``LearnedPolicy(path, policy, intent)`` loads ``policy.pt`` (``export.ExportedPolicy``: torch only)
and drives the benchmark's world as the training environment drove it: the world's observation
goes through the training stack itself, ``WorldSlots`` (the manifest's ``slots``, the robot's
position) and ``vec_env.PolicyVecEnv`` (the manifest's ``observation_config``: comfort-shaped
scans and their three-scan history, f_traj's gait images), fed one world by ``_Feed`` (a one-env
VecEnv that hands over the benchmark's observation: reset at the episode's start, step after),
so the intent model is called once per step on this world's visible pedestrians for the ewarenet
policy; the [-1, 1]^2 action is mapped to ``(v, w)`` by ``actions.to_world`` as the training
wrapper ``PolicyActions`` does. The intent model must feed the same gait window as training did
(``window`` in the manifest).
``path`` None: the newest ``<outputs>/navigation_policy/<policy>/**/export/policy.pt``. ``label``
(the table row's note) states the training budget from the manifest.
"""
from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from ewarenet.contract.integrity import newest_owned
from ewarenet.navigation.policy.actions import to_world
from ewarenet.navigation.policy.export import ExportedPolicy
from ewarenet.navigation.policy.observation import ObservationConfig
from ewarenet.navigation.policy.vec_env import PolicyVecEnv
from ewarenet.navigation.policy.world_wrappers import WorldSlots

POLICIES = ("ewarenet", "crowdmove")
log = logging.getLogger(__name__)


def latest_policy(policy: str, outputs: str | Path = "outputs") -> Path:
    """The newest ``<outputs>/navigation_policy/<policy>/**/export/policy.pt`` (by modification time)
    among those the current user owns in folders no one else can write (``integrity.newest_owned``)."""
    root = Path(outputs) / "navigation_policy" / policy
    found = newest_owned(root, "**/export/policy.pt")
    if found is None:
        raise FileNotFoundError(f"no {root}/**/export/policy.pt of yours: run `python -m ewarenet.navigation.train_policy "
                                f"policy={policy}` first or pass overrides={{ppo_{policy}:{{path:<run>/export/policy.pt}}}}")
    return found


class _Feed(VecEnv):
    """One world whose observation is set from outside (the benchmark steps the world itself)."""

    def __init__(self, observation_space: spaces.Dict, scenario):
        super().__init__(1, observation_space, spaces.Box(-1.0, 1.0, (2,), np.float32))
        self.scenario, self.obs = scenario, None

    def reset(self):
        return {k: np.asarray(v)[None] for k, v in self.obs.items()}

    def step_async(self, actions) -> None:
        pass

    def step_wait(self):
        return self.reset(), np.zeros(1, np.float32), np.zeros(1, bool), [{}]

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise NotImplementedError(f"_Feed has no world to call {method_name} on")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False]


class LearnedPolicy:
    def __init__(self, path: str | Path | None = None, policy: str = "ewarenet", intent=None,
                 outputs: str | Path = "outputs"):
        if policy not in POLICIES:
            raise ValueError(f"learned planner: params.policy must be one of {POLICIES}, got {policy!r}")
        self.path = Path(path) if path else latest_policy(policy, outputs)
        self.net = ExportedPolicy(self.path)
        m = self.net.manifest
        where = self.path.with_name("policy.json")
        for key in ("observation_config", "slots", "total_timesteps"):
            if key not in m:
                raise ValueError(f"{where}: manifest lacks the key {key!r}")
        if m["policy"] != policy:
            raise ValueError(f"{where}: a {m['policy']!r} policy, but the method asks for {policy!r} (params.policy)")
        if policy == "ewarenet":
            if intent is None:
                raise ValueError(f"{self.path}: the ewarenet policy reads intent.pt; give the benchmark an artifact")
            if m.get("window") is not None and int(m["window"]) != int(intent.window):
                raise ValueError(f"{where}: trained on gait windows of {m['window']} frames (key window), the "
                                 f"benchmark's intent model feeds {intent.window}: pass window={m['window']}")
            trained_on = m.get("intent_artifact")
            here = getattr(getattr(intent, "artifact", None), "path", None)
            if trained_on and here and Path(trained_on).resolve() != Path(here).resolve():
                log.warning("%s was trained with the intent artifact %s; the benchmark feeds it %s", self.path,
                            trained_on, here)
        self.policy, self.intent = policy, intent if policy == "ewarenet" else None
        oc = dict(m["observation_config"])
        oc["image_size"] = tuple(oc["image_size"])
        self.config = ObservationConfig(**oc)
        steps, wall = int(m["total_timesteps"]), m.get("wall_s")
        self.label = (f"PPO ({'EWareNet' if policy == 'ewarenet' else 'CrowdMove'}), {steps:,} training steps"
                      + (f", {wall / 60:.1f} min" if wall else "") + f", seed {m.get('seed')}")
        self.last: dict = {}

    def reset(self, env) -> None:
        world = env.unwrapped
        self.scenario = world.scenario
        self.slots = WorldSlots(world, int(self.net.manifest["slots"]))
        self.feed = _Feed(self.slots.observation_space, self.scenario)
        self.builder = PolicyVecEnv(self.feed, self.policy, self.config, self.intent)
        if self.builder.observation_space["scans"].shape != self.net.shapes["scans"]:
            raise ValueError(f"{self.path}: trained on scans {list(self.net.shapes['scans'])}, the world "
                             f"{self.scenario.name} gives {list(self.builder.observation_space['scans'].shape)}")
        self.fresh = True

    def observe(self, observation: dict) -> dict:
        """The policy's observation (batch of one) for the world's ``observation``, as training built it."""
        self.feed.obs = self.slots.observation(observation)
        if self.fresh:
            self.fresh = False
            return self.builder.reset()
        return self.builder.step_wait()[0]

    def act(self, observation: dict, info: dict) -> np.ndarray:
        obs = self.observe(observation)
        a = self.net(obs)[0]
        r = self.scenario.robot
        self.last = {"action": a}
        return to_world(a, float(r.v_max), float(r.w_max)).astype(np.float32)
