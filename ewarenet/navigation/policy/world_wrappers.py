"""Per-world gymnasium wrappers the vectorised policy environment stacks (inside each worker).

- ``WorldSlots``: the world's observation with a fixed number of pedestrian slots (so scenarios
  with different crowds stack into one buffer and a curriculum can switch between them) and the
  robot's ``position`` (``observation.py``: world frame, relative to the arena's centre, in arena
  half-sizes);
- ``ScenarioSwitch``: rebuilds its world for another scenario at the next reset (between
  episodes), seeded from the stream of the first seeded reset, so a seeded run repeats.
"""
from __future__ import annotations

from typing import Callable

import gymnasium
import numpy as np
from gymnasium import spaces

from ewarenet.navigation.policy.observation import POSITION_BOUND

FAR = 1e4                # metres: a bound no world's goal, window or gait reaches


class WorldSlots(gymnasium.ObservationWrapper):
    """``slots`` pedestrian slots: fewer in the world are padded (never visible), more keep the
    visible ones nearest the robot first. Adds ``position`` (2,)."""

    def __init__(self, env: gymnasium.Env, slots: int):
        super().__init__(env)
        if slots < 1:
            raise ValueError(f"WorldSlots: slots must be >= 1, got {slots}")
        self.slots = int(slots)
        inner = env.observation_space
        free = lambda shape: spaces.Box(-FAR, FAR, shape, np.float32)       # any scenario's values fit
        obs = {"scans": inner["scans"], "goal": free((2,)), "velocity": inner["velocity"],
               "pedestrians": free((self.slots, *inner["pedestrians"].shape[1:])),
               "pedestrians_visible": spaces.MultiBinary(self.slots),
               "position": spaces.Box(-POSITION_BOUND, POSITION_BOUND, (2,), np.float32)}
        if "gaits" in inner.spaces:
            obs["gaits"] = free((self.slots, *inner["gaits"].shape[1:]))
        self.observation_space = spaces.Dict(obs)
        x0, y0, x1, y1 = env.unwrapped.scenario.arena
        self._centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        self._half = max(x1 - x0, y1 - y0) / 2 or 1.0

    def observation(self, obs: dict) -> dict:
        visible = np.asarray(obs["pedestrians_visible"]).astype(bool)
        n = len(visible)
        if n > self.slots:          # visible ones first, nearest first (their present position)
            dist = np.hypot(*np.asarray(obs["pedestrians"])[:, -1].T)
            order = np.lexsort((dist, ~visible))[:self.slots]
        else:
            order = np.arange(n)
        out = {"scans": obs["scans"], "goal": obs["goal"], "velocity": obs["velocity"]}
        for key in ("pedestrians", "pedestrians_visible", "gaits"):
            if key in obs:
                a = np.asarray(obs[key])[order]
                pad = np.zeros((self.slots - len(order), *a.shape[1:]), a.dtype)
                out[key] = np.concatenate([a, pad])
        pos = (self.env.unwrapped.pos - self._centre) / self._half
        out["position"] = np.clip(pos, -POSITION_BOUND, POSITION_BOUND).astype(np.float32)
        return out


class ScenarioSwitch(gymnasium.Wrapper):
    """``ScenarioSwitch(make, scenario)``: ``make(scenario) -> env``; ``set_scenario(name)`` builds the
    next world now (a bad name fails at once) and swaps it in at the next reset. Its spaces must
    have the shapes of the first world's (the policy's input cannot change shape)."""

    def __init__(self, make: Callable[[str], gymnasium.Env], scenario: str):
        super().__init__(make(scenario))
        self._make, self.scenario_name = make, scenario
        self._pending: tuple[str, gymnasium.Env] | None = None
        self._rng: np.random.Generator | None = None
        self.observation_space, self.action_space = self.env.observation_space, self.env.action_space

    def set_scenario(self, scenario: str) -> bool:
        """Whether the world will change (False: ``scenario`` is already the current or pending one)."""
        if scenario == (self._pending[0] if self._pending else self.scenario_name):
            return False
        env = self._make(scenario)
        for key, space in self.observation_space.spaces.items():
            have = env.observation_space.spaces.get(key)
            if have is None or have.shape != space.shape:
                raise ValueError(f"scenario {scenario}: observation {key!r} has shape "
                                 f"{None if have is None else list(have.shape)}, the first scenario "
                                 f"{self.scenario_name}'s {list(space.shape)} (lidar beams, observation.history, "
                                 f"body.window and body.library must stay the same across scenarios)")
        first, new = self.env.unwrapped.scenario, env.unwrapped.scenario
        for key, a, b in (("lidar", first.lidar, new.lidar), ("dt", first.dt, new.dt)):
            if a != b:
                raise ValueError(f"scenario {scenario}: {key} {b} differs from the first scenario "
                                 f"{self.scenario_name}'s {a} (the policy reads the same beams at the same rate)")
        if self._pending is not None:
            self._pending[1].close()
        self._pending = (scenario, env)
        return True

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        if self._pending is not None:
            self.env.close()
            self.scenario_name, self.env = self._pending
            self._pending = None
            if seed is None and self._rng is not None:      # a fresh world: seed it from the run's stream
                seed = int(self._rng.integers(2 ** 31))
        return self.env.reset(seed=seed, options=options)
