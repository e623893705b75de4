"""Navigation metrics as pure functions over a recorded episode (numpy only).

The definitions follow Francis et al. 2023, "Principles and guidelines for evaluating social robot
navigation algorithms" (arXiv:2306.16740), Table 1 (success, collision and timeout; path length;
time to goal; SPL after Anderson et al. 2018; minimum distance to people; personal-space
compliance; intrusion time; jerk), plus the EWareNet paper's three: total distance, average time
and the average personal-space deviation, which the paper names but does not define (ours below).

An ``Episode`` holds the robot's and the pedestrians' positions at every recorded state
``k = 0..K`` (``K`` control steps of ``dt`` seconds), each pedestrian's true comfort radius and
the outcome the world reported. A pedestrian absent at a state (a replayed crowd's empty slot)
has NaN position there and is ignored by every metric at that state (NaN distances compare
false and are left out of minima). Distances to people are between centres (proxemics measures
between people, not between body surfaces); a collision is the world's verdict (discs touching),
not recomputed here.

Per-episode values come from ``episode_metrics``; ``summarise`` gives mean and std over episodes
(NaN entries, e.g. the time to goal of a failed episode, are left out of that metric's mean and
counted in ``n``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OUTCOMES = ("success", "collision_person", "collision_obstacle", "timeout")


@dataclass
class Episode:
    """``robot_xy`` (K+1, 2); ``people_xy`` (K+1, P, 2) (NaN where absent); ``comfort`` (P,) or (K+1, P) metres;
    ``goal`` (2,); ``outcome`` one of ``OUTCOMES``; ``dt`` seconds per step."""
    robot_xy: np.ndarray
    people_xy: np.ndarray
    comfort: np.ndarray
    goal: np.ndarray
    outcome: str
    dt: float

    def __post_init__(self):
        self.robot_xy = np.asarray(self.robot_xy, dtype=float)
        n = len(self.robot_xy)
        self.people_xy = np.asarray(self.people_xy, dtype=float).reshape(n, -1, 2)
        self.comfort = np.broadcast_to(np.asarray(self.comfort, dtype=float), self.people_xy.shape[:2])
        self.goal = np.asarray(self.goal, dtype=float)
        if self.robot_xy.ndim != 2 or self.robot_xy.shape[1] != 2 or n < 1:
            raise ValueError(f"robot_xy must be (K+1, 2) with K >= 0, got {self.robot_xy.shape}")
        if self.outcome not in OUTCOMES:
            raise ValueError(f"outcome must be one of {OUTCOMES}, got {self.outcome!r}")
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt!r}")

    @property
    def distances(self) -> np.ndarray:
        """(K+1, P) robot-to-pedestrian centre distances (NaN where the pedestrian is absent)."""
        return np.linalg.norm(self.people_xy - self.robot_xy[:, None], axis=-1)


def path_length(robot_xy) -> float:
    """Path length (Francis et al. Table 1; the paper's "total distance"): ``sum_k ||p_{k+1} - p_k||``."""
    return float(np.linalg.norm(np.diff(np.asarray(robot_xy, dtype=float), axis=0), axis=1).sum())


def time_to_goal(ep: Episode) -> float:
    """Time to goal: ``K * dt`` for a successful episode, NaN otherwise."""
    return (len(ep.robot_xy) - 1) * ep.dt if ep.outcome == "success" else float("nan")


def spl(success: bool, length: float, shortest: float) -> float:
    """Success weighted by path length (Anderson et al. 2018): ``S * l / max(p, l)``, with ``l``
    the shortest path's length and ``p`` the path taken."""
    if not success:
        return 0.0
    return float(shortest / max(length, shortest)) if shortest > 0 else 1.0


def min_distance_to_people(ep: Episode) -> float:
    """Minimum distance to people: ``min_{k,i} ||p_k - h_{k,i}||`` (centres) over the people
    present; NaN with no one present."""
    d = ep.distances
    d = d[np.isfinite(d)]
    return float(d.min()) if d.size else float("nan")


def intrusions(ep: Episode) -> np.ndarray:
    """(K+1,) True where the robot is inside some pedestrian's comfort radius (``d < C_i``)."""
    return (ep.distances < ep.comfort).any(axis=1)


def personal_space_compliance(ep: Episode) -> float:
    """Personal-space compliance: the fraction of recorded states with the robot outside every
    pedestrian's comfort radius."""
    return float(1.0 - intrusions(ep).mean())


def intrusion_time(ep: Episode) -> float:
    """Intrusion time: seconds spent inside some pedestrian's comfort radius (states x ``dt``)."""
    return float(intrusions(ep).sum() * ep.dt)


def jerk(robot_xy, dt: float) -> float:
    """Mean jerk magnitude: ``mean_k ||Delta^3 p_k|| / dt^3`` (third finite difference of the
    positions, m/s^3); NaN with fewer than 4 states."""
    p = np.asarray(robot_xy, dtype=float)
    if len(p) < 4:
        return float("nan")
    return float(np.linalg.norm(np.diff(p, n=3, axis=0), axis=1).mean() / dt ** 3)


def encounters(near: np.ndarray) -> list[tuple[int, int, int]]:
    """Maximal runs of True in each column of ``near`` (K+1, P): ``(pedestrian, first, stop)``."""
    runs = []
    padded = np.pad(near.astype(np.int8), ((1, 1), (0, 0)))
    edges = np.diff(padded, axis=0)
    for i in range(near.shape[1]):
        starts, stops = np.flatnonzero(edges[:, i] == 1), np.flatnonzero(edges[:, i] == -1)
        runs += [(i, int(a), int(b)) for a, b in zip(starts, stops)]
    return runs


def personal_space_deviation(ep: Episode, encounter_radius: float = 3.0) -> tuple[float, int]:
    """The paper's average personal-space deviation, Delta_ps^avg, in metres; the paper gives no
    formula, so we define it. An *encounter* is a maximal run of states in which one pedestrian is
    within ``encounter_radius`` of the robot; for each, ``max(0, C_i - d_min)`` with ``d_min`` the
    smallest centre distance during the run and ``C_i`` that pedestrian's comfort radius at that
    state; averaged over the episode's encounters. Returns ``(deviation, encounters)``; the
    deviation is NaN for an episode without encounters."""
    d = ep.distances
    runs = encounters(d < encounter_radius)
    if not runs:
        return float("nan"), 0
    devs = []
    for i, a, b in runs:
        k = a + int(np.argmin(d[a:b, i]))
        devs.append(max(0.0, ep.comfort[k, i] - d[k, i]))
    return float(np.mean(devs)), len(runs)


def episode_metrics(ep: Episode, shortest: float | None = None, encounter_radius: float = 3.0) -> dict:
    """Every metric of one episode. ``shortest``: the shortest path's length for SPL (default the
    straight line from the start to the goal)."""
    length = path_length(ep.robot_xy)
    l_star = float(np.linalg.norm(ep.goal - ep.robot_xy[0])) if shortest is None else shortest
    dev, n_enc = personal_space_deviation(ep, encounter_radius)
    return {
        **{o: float(ep.outcome == o) for o in OUTCOMES},
        "collision": float(ep.outcome.startswith("collision")),
        "path_length": length,
        "time_to_goal": time_to_goal(ep),
        "spl": spl(ep.outcome == "success", length, l_star),
        "min_distance_to_people": min_distance_to_people(ep),
        "personal_space_compliance": personal_space_compliance(ep),
        "intrusion_time": intrusion_time(ep),
        "jerk": jerk(ep.robot_xy, ep.dt),
        "personal_space_deviation": dev,
        "encounters": float(n_enc),
    }


def summarise(rows: list[dict]) -> dict[str, dict]:
    """Mean, std (population) and ``n`` (episodes with a finite value) of every metric; rates are
    means of 0/1 values. The paper's "average time" is ``time_to_goal``'s mean (successes only)."""
    out = {}
    for key in rows[0] if rows else ():
        v = np.array([r[key] for r in rows], dtype=float)
        v = v[np.isfinite(v)]
        out[key] = {"mean": float(v.mean()) if v.size else float("nan"),
                    "std": float(v.std()) if v.size else float("nan"), "n": int(v.size)}
    return out
