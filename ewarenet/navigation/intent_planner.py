"""The intent-aware sampling planner (dynamic-window style) and the factory of its three variants.

Every control step: sample constant controls ``(v, w)`` on a grid over the unicycle's limits (or
over the dynamic window ``v_prev +- a_v dt``, ``w_prev +- a_w dt`` with ``accel`` given), roll each
out for ``T = round(horizon / dt)`` steps exactly as the world integrates it (heading midpoint),
in the robot's frame, and pick the feasible sample of least cost

    J = goal_weight * (v_max t_k + D(p_k))     (k: the last step, or the first within the goal's tolerance)
      + heading_weight * |the way to the goal at step k| / pi
      + comfort_weight * agg_t sum_i g_i(p_t; q_i(t))          (agg: mean or max over the horizon)
      + obstacle_weight * max(0, 1 - clearance / obstacle_margin)
      + smooth_weight * ((dv / v_max)^2 + (dw / w_max)^2)      (change from the last command)
      + people_weight * clip(1 - c_people / people_soft_margin, 0, 2)   (the soft clearance to people)

with ``D`` the path length to the goal around the static obstacles (``goal_field.GoalField``, built
once per goal; the straight distance in a world without obstacles or with ``goal_field=False``) and
its descent the "way", ``g_i`` pedestrian i's comfort-space Gaussian (``comfort.py``, the spec's
asymmetric form, its ``C_i`` and heading from the predictor) placed on its *predicted* position ``q_i(t)`` at the rollout's
time ``t`` (the forecast interpolated linearly; past its horizon continued at its mean velocity).
Infeasible: the robot's disc within ``robot.radius`` of an obstacle edge at any rollout step (with
``v_max dt`` below the robot's diameter, crossing an edge between steps cannot go unseen), or unsafe
for people (``safety.py``, independent of ``C_i``: the comfort cost shapes comfort on top and never
removes safety): no stop contingency of the rollout (drive it k steps, then stand) keeps the robot
out of discs of radius ``robot.radius + person_radius + people_margin + margin_growth * t`` around
every hypothesis of where each person may be (the forecast, the constant-velocity continuation of
its observed window, and ``memory`` seconds of the people who left the field of view, ``tracks.py``),
over the whole horizon. ``c_people`` is the whole rollout's clearance to those discs. When no sample
is safe, the safe ones against the discs without growth are taken; when none is, the one whose best
contingency keeps the most room (brake, turn or drive away: standing still is itself a sample, and
is unsafe when someone is foreseen to walk into the robot). When the robot has stalled (moved
less than 5 cm in ``stall_time`` seconds), ``D`` is for ``detour_hold`` seconds the path length
around the map *and* the people standing still (``_detour_field``): a person standing between the
robot and its goal is otherwise a local minimum it never leaves.

Units: the goal term is metres (1 m ~ 1 s at v_max 1), ``g`` is ``C_i`` (about 1 m) at a person's
centre, so ``comfort_weight`` 2 trades a full intrusion for 2 m (2 s) of detour or waiting. Vega's
Gaussian is broad (2 m ahead): weight 4 makes a lone crossing pedestrian be waited for, but freezes
the robot in dense crowds (timeouts); 2 was the better compromise on ``crossing`` and ``dense``.
``comfort_agg`` max: the worst moment of the rollout (mean dilutes a short close pass).

Vectorised over samples x time x pedestrians in numpy; static obstacles in reach only (edges
within ``v_max * horizon + margins`` of the robot are kept each step).

Variants (``make_intent_planner``): ``intent`` (``IntentPredictor``), ``intent_uniform`` (its
predictions, emotion-free ``C_i``), ``constant_velocity`` (``ConstantVelocityPredictor``).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from ewarenet.navigation import safety
from ewarenet.navigation.comfort import comfort_sigmas, comfort_value, person_frame
from ewarenet.navigation.geometry import length, nearest_on_segments, to_frame
from ewarenet.navigation.goal_field import GoalField
from ewarenet.navigation.intent import constant_velocity
from ewarenet.navigation.predictors import ConstantVelocityPredictor, Forecast, IntentPredictor
from ewarenet.navigation.tracks import TrackMemory

VARIANTS = ("intent", "intent_uniform", "constant_velocity")


def positions_at(forecast: Forecast, times) -> np.ndarray:
    """Each pedestrian's position at ``times`` (T,) seconds from now: ``(N, T, 2)``; linear between
    the present and the forecast's steps, past the last one at the forecast's mean velocity (its
    end minus the present over its horizon). Not the last step's velocity: one frame difference of a
    predicted path at 30 fps, stretched over the 0.6 s past a 1 s forecast, tripled intent.pt's
    error at 1.6 s on the replays (``scripts/nav_forecast_error.py``)."""
    track = np.concatenate([forecast.present[:, None], forecast.future], axis=1)     # (N, K + 1, 2)
    K = track.shape[1] - 1
    s = np.asarray(times, dtype=float) / forecast.dt
    i0 = np.minimum(np.floor(s).astype(int), K - 1)
    frac = np.minimum(s - i0, 1.0)[None, :, None]
    inside = track[:, i0] + frac * (track[:, i0 + 1] - track[:, i0])
    past = np.maximum(s - K, 0.0)[None, :, None]          # steps beyond the forecast's end
    return inside + past * (track[:, K:] - track[:, :1]) / K


class IntentPlanner:
    """``IntentPlanner(predictor, *, horizon=1.6, v_samples=9, w_samples=21, accel=None,
    goal_weight=1.0, heading_weight=0.3, comfort_weight=2.0, comfort_agg="max",
    obstacle_weight=0.5, obstacle_margin=0.5, people_margin=0.1, smooth_weight=0.05,
    person_radius=None, sigmas=None, goal_field=True, field_resolution=0.1, safety=True,
    margin_growth=0.0, people_weight=0.5, people_soft_margin=0.5, stops=(1, 2, 4, 8), memory=0.0,
    hypotheses="forecast+cv", memory_growth=None, memory_soft=True, stall_time=1.0, detour_hold=3.0)``
    (``stall_time=0``: no stall detour); ``accel`` ``(a_v, a_w)`` (m/s^2, rad/s^2) or None (the
    whole box each step: the world limits no acceleration); ``person_radius`` None: the scenario's
    ``crowd.radius``; ``sigmas`` the comfort Gaussian's (default Vega's).

    People safety (``safety.py``; ``safety=False``: the planner before issue 19, a hard margin
    ``people_margin`` on the forecast's centres only): hard radius ``radius + person_radius +
    people_margin + margin_growth * (t + age)`` around the forecast and (``hypotheses``
    ``"forecast+cv"``) the constant-velocity continuation of each observed window, and around
    people remembered for ``memory`` seconds after leaving the field of view (``tracks.py``); a
    rollout is feasible when one of its stop contingencies (``stops``, in control steps) keeps out
    of all of them; ``people_weight * clip(1 - clearance / people_soft_margin, 0, 2)`` the soft
    cost on the whole rollout's clearance (``memory_soft`` False: of the people seen now only);
    ``memory_growth`` (None: ``margin_growth``) widens a remembered track's disc per second of its age.
    C_i shapes the comfort cost only.

    ``margin_growth`` is 0 by default, measured: the forecasts' uncertainty enters as their
    disagreement (the union of the forecast and constant velocity), not as a disc that widens with
    the horizon. With 0.3 m/s (the order of constant velocity's error growth on the replays,
    0.14-0.24 m/s mean at 1.6 s) the robot yielded and lingered among people who do not react, and
    was walked into from its blind side: hotel replay, seeds 0-19, 12 of 20 episodes with a collision
    against 7 of 20 with 0 (0.1 m/s: 9 of 20); the stop contingencies, by contrast, helped (11 of 20
    without them).

    ``memory`` is 0 (off) by default, measured: with 2 s every episode of the ETH replay hit someone
    (seeds 0-19, both predictors; 0 of 20 without it), on the other three replays it changed
    nothing beyond the episode-to-episode spread. Remembered people walking across the robot's way
    made it dodge along their direction of travel and stop inside their stream, where the next,
    unseen walker came from behind. ``memory: 2.0`` switches it on."""

    def __init__(self, predictor, *, horizon: float = 1.6, v_samples: int = 9, w_samples: int = 21,
                 accel=None, goal_weight: float = 1.0, heading_weight: float = 0.3, comfort_weight: float = 2.0,
                 comfort_agg: str = "max", obstacle_weight: float = 0.5, obstacle_margin: float = 0.5,
                 people_margin: float = 0.1, smooth_weight: float = 0.05, person_radius: float | None = None,
                 sigmas: dict | None = None, goal_field: bool = True, field_resolution: float = 0.1,
                 safety: bool = True, margin_growth: float = 0.0, people_weight: float = 0.5,
                 people_soft_margin: float = 0.5, stops=(1, 2, 4, 8), memory: float = 0.0,
                 hypotheses: str = "forecast+cv", memory_growth: float | None = None, memory_soft: bool = True,
                 stall_time: float = 1.0, detour_hold: float = 3.0):
        if comfort_agg not in ("mean", "max"):
            raise ValueError(f"IntentPlanner: comfort_agg must be 'mean' or 'max', got {comfort_agg!r}")
        if not horizon > 0 or v_samples < 2 or w_samples < 2:
            raise ValueError(f"IntentPlanner: horizon must be > 0 and v_samples, w_samples >= 2, got "
                             f"{horizon}, {v_samples}, {w_samples}")
        if hypotheses not in ("forecast", "forecast+cv"):
            raise ValueError(f"IntentPlanner: hypotheses must be 'forecast' or 'forecast+cv', got {hypotheses!r}")
        if margin_growth < 0 or people_margin < 0 or not people_soft_margin > 0:
            raise ValueError(f"IntentPlanner: margin_growth and people_margin must be >= 0 and people_soft_margin > 0, "
                             f"got {margin_growth!r}, {people_margin!r}, {people_soft_margin!r}")
        self.predictor, self.horizon = predictor, float(horizon)
        self.v_samples, self.w_samples = int(v_samples), int(w_samples)
        self.accel = None if accel is None else tuple(float(a) for a in accel)
        self.goal_weight, self.heading_weight = goal_weight, heading_weight
        self.comfort_weight, self.comfort_agg = comfort_weight, comfort_agg
        self.obstacle_weight, self.obstacle_margin = obstacle_weight, obstacle_margin
        self.people_margin, self.smooth_weight = people_margin, smooth_weight
        self._person_radius = person_radius
        self.sigmas = comfort_sigmas(sigmas)
        self.goal_field, self.field_resolution = bool(goal_field), float(field_resolution)
        self.safety, self.margin_growth = bool(safety), float(margin_growth)
        self.people_weight, self.people_soft_margin = float(people_weight), float(people_soft_margin)
        self.stops, self.hypotheses = tuple(int(k) for k in stops), hypotheses
        self._memory = float(memory)
        self.memory_growth = self.margin_growth if memory_growth is None else float(memory_growth)
        self.memory_soft = bool(memory_soft)
        if stall_time < 0 or detour_hold < 0:
            raise ValueError(f"IntentPlanner: stall_time and detour_hold must be >= 0, got {stall_time!r}, {detour_hold!r}")
        self.stall_time, self.detour_hold = float(stall_time), float(detour_hold)
        self.last: dict = {}

    def reset(self, env) -> None:
        s = env.unwrapped.scenario
        self.dt, self.radius, self.goal_tolerance = float(s.dt), float(s.robot.radius), float(s.robot.goal_tolerance)
        self.v_max, self.w_max = float(s.robot.v_max), float(s.robot.w_max)
        self.person_radius = float(s.crowd.radius if self._person_radius is None else self._person_radius)
        self.segments = s.segments
        self.T = max(1, int(round(self.horizon / self.dt)))
        self.times = np.arange(1, self.T + 1) * self.dt
        self.reach = self.v_max * self.T * self.dt + self.radius + self.obstacle_margin
        self.prev = np.zeros(2)
        self._scenario, self._field, self._field_goal = s, None, None
        self.memory = TrackMemory(self._memory, s.lidar.fov_deg, s.lidar.range, self.person_radius, self.margin_growth)
        self.steps = 0
        # the robot's positions over the last stall_time (a full deque spans it)
        self._trail = deque(maxlen=max(2, int(round(self.stall_time / self.dt)) + 1))
        self._detour, self._detour_until = None, -1.0
        if hasattr(self.predictor, "reset"):
            self.predictor.reset(env)

    # --- sampling and rollouts -----------------------------------------------------------------
    def controls(self) -> np.ndarray:
        """(M, 2) sampled ``(v, w)``: the grid over the (dynamic) window, plus the last command."""
        v_lo, v_hi, w_lo, w_hi = 0.0, self.v_max, -self.w_max, self.w_max
        if self.accel is not None:
            dv, dw = self.accel[0] * self.dt, self.accel[1] * self.dt
            v_lo, v_hi = max(v_lo, self.prev[0] - dv), min(v_hi, self.prev[0] + dv)
            w_lo, w_hi = max(w_lo, self.prev[1] - dw), min(w_hi, self.prev[1] + dw)
        v, w = np.meshgrid(np.linspace(v_lo, v_hi, self.v_samples), np.linspace(w_lo, w_hi, self.w_samples))
        return np.concatenate([np.stack([v.ravel(), w.ravel()], axis=1), self.prev[None]])

    def rollout(self, u) -> tuple[np.ndarray, np.ndarray]:
        """Constant controls ``u`` (M, 2) from the robot's pose (the origin, heading 0): positions
        (M, T, 2) and headings (M, T), integrated as the world does (``world.step``)."""
        v, w = u[:, :1], u[:, 1:]
        heading = w * self.times                                        # (M, T) after each step
        mid = heading - w * (self.dt / 2)
        p = np.stack([np.cumsum(v * self.dt * np.cos(mid), axis=1), np.cumsum(v * self.dt * np.sin(mid), axis=1)], -1)
        return p, heading

    # --- costs -------------------------------------------------------------------------------------
    def obstacle_clearance(self, p, info) -> np.ndarray:
        """(M,) the least distance of the robot's disc edge to an obstacle edge over each rollout."""
        if not len(self.segments):
            return np.full(len(p), np.inf)
        segs = to_frame(self.segments, np.asarray(info["robot_xy"], float), float(info["robot_heading"]))
        near = segs[length(nearest_on_segments(np.zeros((1, 2)), segs)[0]) < self.reach]
        if not len(near):
            return np.full(len(p), np.inf)
        d = length(nearest_on_segments(p.reshape(-1, 2), near) - p.reshape(-1, 1, 2)).min(axis=1)
        return d.reshape(p.shape[:2]).min(axis=1) - self.radius

    def people_terms(self, p, forecast: Forecast, q=None) -> tuple[np.ndarray, np.ndarray]:
        """(M,) clearance to the predicted people (disc edges) and (M,) the comfort intrusion
        ``agg_t sum_i g_i``, pedestrians at their predicted positions at each rollout time (``q``
        (N, T, 2): those positions if already computed)."""
        M = len(p)
        if not len(forecast):
            return np.full(M, np.inf), np.zeros(M)
        q = (positions_at(forecast, self.times) if q is None else q).transpose(1, 0, 2)      # (T, N, 2)
        dx, dy = p[:, :, None, 0] - q[None, :, :, 0], p[:, :, None, 1] - q[None, :, :, 1]   # (M, T, N)
        # the Gaussian in each pedestrian's own frame (u ahead, w to its left, comfort.py)
        u, w = person_frame(dx, dy, np.asarray(forecast.heading, float))
        clearance = np.sqrt((u * u + w * w).min(axis=(1, 2))) - self.radius - self.person_radius
        g = comfort_value(u, w, forecast.C, self.sigmas)
        per_step = g.sum(axis=2)                                        # (M, T): summed over people
        return clearance, per_step.mean(axis=1) if self.comfort_agg == "mean" else per_step.max(axis=1)

    def goal_terms(self, p, heading, observation, info) -> tuple[np.ndarray, np.ndarray]:
        """(M,) each rollout's estimate of the way to the goal, ``v_max t_k + D(p_k)`` metres at its
        last step k, or at its first step within the goal's tolerance (the episode ends there: a
        rollout through the goal scores its arrival time, not where it would drive on), with ``D`` the grid path length around the
        obstacles with a map, else the straight distance; and (M,) the heading's deviation from the
        way there (the field's descent, or the goal's bearing) at that step, in [0, 1]."""
        M = len(p)
        detour = self._detour_field(observation, info)
        if detour is not None or (self.goal_field and len(self.segments)):
            field = detour if detour is not None else self._goal_field(np.asarray(info["goal_xy"], float))
            xy, th = np.asarray(info["robot_xy"], float), float(info["robot_heading"])
            c, s = np.cos(th), np.sin(th)
            world = xy + np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], -1)
            left = field.value(world)                                   # (M, T)
            k = self._arrival_step(left)
            e, h = world[np.arange(M), k], field.res
            grad = np.stack([field.value(e + [h, 0]) - field.value(e - [h, 0]),
                             field.value(e + [0, h]) - field.value(e - [0, h])], -1)
            way = np.arctan2(-grad[:, 1], -grad[:, 0]) - th             # the descent, in the robot's frame
        else:
            to_goal = np.asarray(observation["goal"], dtype=float) - p   # (M, T, 2)
            left = length(to_goal)
            k = self._arrival_step(left)
            g = to_goal[np.arange(M), k]
            way = np.arctan2(g[:, 1], g[:, 0])
        estimate = left[np.arange(M), k] + self.v_max * self.times[k]
        # where the goal is reached the heading no longer matters
        deviation = np.where(left[np.arange(M), k] < self.goal_tolerance, 0.0, way - heading[np.arange(M), k])
        return estimate, np.abs((deviation + np.pi) % (2 * np.pi) - np.pi) / np.pi

    def _arrival_step(self, left) -> np.ndarray:
        arrived = left < self.goal_tolerance
        return np.where(arrived.any(axis=1), arrived.argmax(axis=1), left.shape[1] - 1)

    def _goal_field(self, goal) -> GoalField:
        if self._field is None or not np.allclose(goal, self._field_goal):
            s = self._scenario
            self._field = GoalField(goal, s.obstacles, self._field_bounds(), self.radius + 0.05, self.field_resolution)
            self._field_goal = goal.copy()
        return self._field

    def _field_bounds(self, *points) -> tuple:
        """A goal field's grid: the arena, the obstacles and ``points`` (K, 2), 1.5 m around."""
        s = self._scenario
        pts = np.concatenate([np.reshape(s.arena, (2, 2)), *[np.asarray(o) for o in s.obstacles], *points])
        return (*(pts.min(axis=0) - 1.5), *(pts.max(axis=0) + 1.5))

    def _detour_field(self, observation: dict, info: dict) -> GoalField | None:
        """The way to the goal around the static map *and* the people standing still, while the robot
        is stalled: it has moved less than 5 cm in the last ``stall_time`` seconds, and for
        ``detour_hold`` seconds after (so a detour once begun is not dropped half-way). Why: the
        sampling planner scores the straight way to the goal, and a person who stopped between the
        robot and its goal (CrowdNav's humans stand at their goals) is a local minimum it never
        leaves: every rollout towards the goal breaks the hard clearance, and turning away scores
        worse than standing (100 circle crossings: all 12 timeouts were the robot frozen for 15 s
        or more 0.62-0.79 m from a standing person). Standing: a visible person whose observed
        window moved less than 5 cm over its last second; each blocks a disc of the hard clearance's
        radius. None when not stalled, or when nobody stands."""
        now = self.steps * self.dt
        xy = np.asarray(info["robot_xy"], float)
        self._trail.append(xy.copy())
        stalled = (self.stall_time > 0 and len(self._trail) == self._trail.maxlen
                   and np.hypot(*(self._trail[-1] - self._trail[0])) < 0.05)
        if stalled:
            self._detour_until = now + self.detour_hold
        if now > self._detour_until:
            self._detour = None
            return None
        windows = np.asarray(observation["pedestrians"], dtype=float)
        if windows.ndim != 3 or windows.shape[1] < 2:          # no history: standing cannot be told
            return None
        seen = np.asarray(observation["pedestrians_visible"]).astype(bool)
        last = max(1, min(windows.shape[1] - 1, int(round(1.0 / self.dt))))
        still = seen & (np.hypot(*(windows[:, -1] - windows[:, -1 - last]).T) < 0.05)
        if not still.any():
            return None
        th = float(info["robot_heading"])
        c, s = np.cos(th), np.sin(th)
        local = windows[still, -1]
        people = xy + np.stack([c * local[:, 0] - s * local[:, 1], s * local[:, 0] + c * local[:, 1]], -1)
        key = (tuple(np.round(np.asarray(info["goal_xy"], float), 2)), tuple(np.round(people, 1).ravel()))
        if self._detour is None or self._detour[0] != key:
            # the robot's centre kept out of the hard clearance (less 5 cm: a robot stalled right at its
            # edge must not find its own cell blocked)
            clearance = np.full(len(people), self.radius + self.person_radius + self.people_margin - 0.05)
            field = GoalField(np.asarray(info["goal_xy"], float), self._scenario.obstacles, self._field_bounds(people),
                              self.radius + 0.05, max(self.field_resolution, 0.1), discs=(people, clearance))
            self._detour = (key, field)
        return self._detour[1]

    def hypotheses_of(self, forecast: Forecast, q, observation: dict, info: dict):
        """Where people may be at the rollout times: centres (B, T, 2), hard radii at t = 0 (B,) and
        (B,) True for the people seen now: the forecast's (``q`` (N, T, 2)), the observed windows
        continued at constant velocity (unless ``hypotheses="forecast"`` or they equal the forecast),
        the remembered unseen people."""
        now = self.steps * self.dt
        present, velocity, age, _ = self.memory.update(now, observation["pedestrians"], observation["pedestrians_visible"],
                                                       info["robot_xy"], info["robot_heading"], self.dt)
        self._remembered = len(present)
        centres, ages = [q], [np.zeros(len(q))]
        seen = np.asarray(observation["pedestrians_visible"]).astype(bool)[forecast.index] if len(forecast) else []
        if self.hypotheses == "forecast+cv" and np.any(seen):
            windows = np.asarray(observation["pedestrians"], dtype=float)[forecast.index[seen]]
            cv = constant_velocity(windows, self.dt, self.T) if windows.shape[1] > 1 else np.repeat(windows[:, -1:], self.T, 1)
            if not np.allclose(cv, q[seen], atol=1e-6):
                centres.append(cv), ages.append(np.zeros(len(cv)))
        if len(present):
            centres.append(present[:, None] + self.times[None, :, None] * velocity[:, None]), ages.append(age)
        age = np.concatenate(ages)
        seen_now = np.arange(len(age)) < len(age) - len(present)        # the remembered come last
        # a remembered track's age widens its disc as a forecast's horizon does
        return (np.concatenate(centres), self.radius + self.person_radius + self.people_margin + self.memory_growth * age,
                seen_now)

    def act(self, observation: dict, info: dict) -> np.ndarray:
        u = self.controls()
        p, heading = self.rollout(u)
        to_go, bearing = self.goal_terms(p, heading, observation, info)
        clear_obs = self.obstacle_clearance(p, info)
        forecast = self.predictor.predict(observation)
        q = positions_at(forecast, self.times) if len(forecast) else np.zeros((0, self.T, 2))
        clear_people, comfort = self.people_terms(p, forecast, q)
        du = (u - self.prev) / [self.v_max, self.w_max]
        cost = (self.goal_weight * to_go + self.heading_weight * bearing + self.comfort_weight * comfort
                + self.obstacle_weight * np.clip(1 - clear_obs / self.obstacle_margin, 0, 1)
                + self.smooth_weight * (du ** 2).sum(axis=1))
        if self.safety:
            centres, base, seen_now = self.hypotheses_of(forecast, q, observation, info)
            safe, ok, room, full = safety.clearances(p, centres, base, self.times, self.margin_growth, self.stops,
                                                     None if self.memory_soft else seen_now, self.people_soft_margin)
            cost = cost + self.people_weight * np.clip(1 - full / self.people_soft_margin, 0, 2)
            clear = clear_obs > 0
            feasible = clear & safe if (clear & safe).any() else clear & ok
        else:
            room = None
            feasible = (clear_obs > 0) & (clear_people > self.people_margin)
        if feasible.any():
            best = int(np.argmin(np.where(feasible, cost, np.inf)))
        else:       # nothing safe: clear of the (certain) map first, then the most room from people
            room = np.where(clear_obs > 0, room if self.safety else clear_people, clear_obs - 1e3)
            best = int(np.lexsort((cost, -np.round(room, 3)))[0])
        self.prev = u[best].copy()
        self.steps += 1
        self.last = {"controls": u, "rollouts": p, "cost": cost, "comfort": comfort, "feasible": feasible,
                     "best": best, "forecast": forecast, "remembered": self._remembered if self.safety else 0}
        return u[best].astype(np.float32)


def make_intent_planner(variant: str, model=None, *, fps: float | None = None, window: int | None = None,
                        cv_steps: int = 20, cv_step_dt: float = 0.1, **planner_kwargs) -> IntentPlanner:
    """One of ``VARIANTS``: ``intent`` / ``intent_uniform`` need ``model`` (an ``intent.IntentModel``, or
    an artifact path loaded with the gait windows' ``fps`` and ``window``); ``constant_velocity``
    continues the observed windows (``cv_steps`` of ``cv_step_dt``). ``planner_kwargs`` go to
    ``IntentPlanner`` (weights, horizon, sample counts)."""
    if variant == "constant_velocity":
        return IntentPlanner(ConstantVelocityPredictor(cv_steps, cv_step_dt), **planner_kwargs)
    if variant not in VARIANTS:
        raise ValueError(f"unknown intent planner variant {variant!r} (variants: {', '.join(VARIANTS)})")
    if model is None:
        raise ValueError(f"intent planner variant {variant!r} needs model= (an IntentModel or an intent.pt path)")
    if not hasattr(model, "predict"):
        from ewarenet.navigation.intent import IntentModel
        if fps is None:
            raise ValueError(f"intent planner variant {variant!r}: loading {model} needs fps= (the gait windows' rate)")
        model = IntentModel(model, fps=fps, window=window)
    return IntentPlanner(IntentPredictor(model, uniform=variant == "intent_uniform"), **planner_kwargs)
