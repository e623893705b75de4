"""Planners behind one interface, the one the learned policy will implement too:
``reset(env)`` at an episode's start and ``act(observation, info) -> [v, w]`` (the world's action).

What a planner may know: the static map and its own limits (``env.unwrapped.scenario``: obstacles,
walls, arena, robot radius, ``v_max``, ``w_max``, ``dt``, given at ``reset``), its own pose and the
goal (``info["robot_xy"]``, ``info["robot_heading"]``, ``info["goal_xy"]``: a localised robot),
and the people only as its sensors see them (the observation: lidar scans, each visible
pedestrian's window in the robot's frame, their gaits). ``info``'s ground truth about people
(``people_xy``, ``emotion``, ``comfort_radius``) is for the metrics, never for planning.

The baseline lives here: ``GoToGoal`` turns towards the goal and drives at full speed once
roughly facing it, blind to people and obstacles (the sanity check: it must arrive in an empty
world; anything cleverer must beat it in a crowd). The others: ``sampling_based.RRTPlanner`` and
``PRMPlanner`` (OMPL, replanning around the people seen, followed by ``pursuit.PurePursuit``),
``reactive.SocialForceRobot`` and the intent-aware sampling planner ``intent_planner.IntentPlanner``.
``observed_people`` is the one place the people seen are turned into world coordinates.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

from ewarenet.navigation.geometry import to_world


class Planner(Protocol):
    def reset(self, env) -> None: ...

    def act(self, observation: dict, info: dict) -> np.ndarray: ...


class GoToGoal:
    """Proportional heading control towards the goal: ``w = clip(gain * bearing)``, ``v = v_max``
    scaled down by ``cos(bearing)`` (zero when the goal is behind: turn in place first)."""

    def __init__(self, v_max: float = 1.0, w_max: float = 1.0, gain: float = 2.0):
        self.v_max, self.w_max, self.gain = v_max, w_max, gain

    def reset(self, env=None) -> None:
        """Stateless."""

    def act(self, observation: dict, info: dict | None = None) -> np.ndarray:
        gx, gy = np.asarray(observation["goal"], dtype=float)
        bearing = np.arctan2(gy, gx)
        v = self.v_max * max(0.0, np.cos(bearing))
        w = float(np.clip(self.gain * bearing, -self.w_max, self.w_max))
        return np.array([v, w], dtype=np.float32)


def observed_people(observation: dict, info: dict) -> np.ndarray:
    """(k, history, 2) world positions of the pedestrians visible now, each one's observed window
    (oldest first): the observation's robot-frame windows (x ahead, y left) rotated by the robot's
    heading and moved to its position. ``[:, -1]`` is where they are now."""
    seen = np.asarray(observation["pedestrians_visible"]).astype(bool)
    rel = np.asarray(observation["pedestrians"], dtype=float)[seen]
    return to_world(rel, np.asarray(info["robot_xy"], dtype=float), float(info["robot_heading"]))


def run_episode(env, planner: Planner, seed: int | None = None):
    """Roll one episode out; returns the world's ``episode()`` record (for ``metrics``) and the
    summed reward."""
    obs, info = env.reset(seed=seed)
    planner.reset(env)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(planner.act(obs, info))
        total += reward
        done = terminated or truncated
    return env.unwrapped.episode(), total
