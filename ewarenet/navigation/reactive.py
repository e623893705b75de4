"""A reactive robot: the robot as one more social-force agent (Helbing & Molnar 1995; the force
terms of ``crowd.py``, reused as they are), its wished velocity turned into unicycle commands.

Each step, with ``u`` the robot's present velocity (``v`` along its heading), the force ``F`` on a
one-agent ``Crowd`` (goal attraction at ``v_max`` with relaxation ``tau``, repulsion from the
pedestrians seen now, each a body of ``crowd.radius``, and from the obstacle edges) gives the wished
velocity ``u* = u + F dt`` (at most ``v_max``), and

    err = angle(u*) - heading,   w = clip(gain * err, +-w_max),   v = clip(|u*| cos(err), 0, v_max).

Its parameters (``SocialForce``'s, defaults ``ROBOT_FORCE``) are keywords. Reactive only: it
stalls in front of a wall square across its way (a local minimum of the field), which is what the
planners are for.

Why social force and not ORCA (pyrvo, navground): the crowd is social force already (``crowd.py``
says why: vectorised, no compiled dependency), so this robot costs a few array operations and adds
no dependency; ORCA's guarantee of collision-free velocities holds only among agents that all
run ORCA, which these pedestrians do not, and it would need pyrvo or navground installed for one
baseline.
"""
from __future__ import annotations

import numpy as np

from ewarenet.navigation.crowd import Crowd, SocialForce
from ewarenet.navigation.planners import observed_people

# the pedestrians' terms, with a quicker relaxation (tau 0.4 s, theirs 0.5 s); a longer range B
# (0.5 m) kept more room but froze the robot in the corridor with 10 people (seeds 0-3, tau 0.4:
# 4 timeouts at B = 0.5, 1 at B = 0.3)
ROBOT_FORCE = SocialForce(tau=0.4, A=10.0, B=0.3, anisotropy=0.35, A_obstacle=10.0, B_obstacle=0.2)


class SocialForceRobot:
    def __init__(self, tau: float = ROBOT_FORCE.tau, A: float = ROBOT_FORCE.A, B: float = ROBOT_FORCE.B,
                 anisotropy: float = ROBOT_FORCE.anisotropy, A_obstacle: float = ROBOT_FORCE.A_obstacle,
                 B_obstacle: float = ROBOT_FORCE.B_obstacle, gain: float = 2.0):
        for key, value in (("tau", tau), ("B", B), ("B_obstacle", B_obstacle), ("gain", gain)):
            if not value > 0:
                raise ValueError(f"SocialForceRobot: {key} must be positive, got {value!r}")
        self.params = SocialForce(tau=tau, A=A, B=B, anisotropy=anisotropy, A_obstacle=A_obstacle,
                                  B_obstacle=B_obstacle)
        self.gain = gain

    def reset(self, env) -> None:
        s = env.unwrapped.scenario
        self.v_max, self.w_max, self.dt = s.robot.v_max, s.robot.w_max, s.dt
        self.radius, self.person, self.segments = s.robot.radius, s.crowd.radius, s.segments

    def wished_velocity(self, observation: dict, info: dict) -> np.ndarray:
        """``u*`` (world frame, m/s): the present velocity plus one step of the social force."""
        xy, heading = np.asarray(info["robot_xy"], float), float(info["robot_heading"])
        u = float(observation["velocity"][0]) * np.array([np.cos(heading), np.sin(heading)])
        me = Crowd([xy], [u], [info["goal_xy"]], [self.v_max], [self.radius], np.zeros((1, 4)),
                   np.zeros((1, 4)), self.params, rng=None)
        people = observed_people(observation, info)[:, -1]
        wish = u + me.forces(people, np.full(len(people), self.person), self.segments)[0] * self.dt
        speed = np.hypot(*wish)
        return wish * min(1.0, self.v_max / max(speed, 1e-9))

    def act(self, observation: dict, info: dict) -> np.ndarray:
        wish = self.wished_velocity(observation, info)
        err = float((np.arctan2(wish[1], wish[0]) - info["robot_heading"] + np.pi) % (2 * np.pi) - np.pi)
        v = float(np.clip(np.hypot(*wish) * np.cos(err), 0.0, self.v_max))
        return np.array([v, np.clip(self.gain * err, -self.w_max, self.w_max)], np.float32)
