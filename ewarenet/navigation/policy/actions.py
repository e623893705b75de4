"""PPO's actions to the world's: a Gaussian policy's action, clipped to [-1, 1]^2 (SB3 clips to the
action space rather than squashing), mapped affinely onto the robot's limits

    v = (a_0 + 1) / 2 * v_max      in [0, v_max]
    w = a_1 * w_max                in [-w_max, w_max]

(the paper: v in [0, 1], w in [-1, 1], the world's defaults)."""
from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces


def to_world(action, v_max: float, w_max: float) -> np.ndarray:
    """``[v, w]`` for a normalised ``action`` (..., 2), clipped to [-1, 1] first."""
    a = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
    return np.stack([(a[..., 0] + 1.0) / 2.0 * v_max, a[..., 1] * w_max], axis=-1)


class PolicyActions(gymnasium.ActionWrapper):
    """The world with the action space ``Box(-1, 1, (2,))``; the limits are the scenario's
    ``robot.v_max`` / ``robot.w_max``."""

    def __init__(self, env: gymnasium.Env):
        super().__init__(env)
        robot = env.unwrapped.scenario.robot
        self.v_max, self.w_max = float(robot.v_max), float(robot.w_max)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def action(self, action) -> np.ndarray:
        return to_world(action, self.v_max, self.w_max)
