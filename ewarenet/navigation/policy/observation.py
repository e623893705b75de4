"""The learned policy's observation, built from the world's observation and ``intent.pt``'s forecast
(``predictors.Forecast``: robot frame, visible pedestrians only). numpy only.

EWareNet (``policy="ewarenet"``), a ``gymnasium.spaces.Dict`` of float32 boxes:

- ``scans`` (3, beams), metres: the last three lidar scans, oldest first, each *comfort-shaped* when
  it was taken (``comfort_scan``): every visible pedestrian's comfort space is the contour where
  its asymmetric Gaussian (``comfort.comfort_field``: ``C_i`` from intent.pt's emotion and view
  group, heading from the predicted motion) equals ``comfort_threshold``, placed on its present
  position and on ``comfort_steps`` of its predicted ones (evenly over the forecast, the last one
  included); each beam reads the nearer of the raw return and its first crossing of a contour.
  Contours are ray-cast exactly (per half-plane ahead of / behind the pedestrian the exponent is
  a quadratic in the beam's range). With the default threshold 0.7 a neutral pedestrian facing the
  robot (C = 0.92 m) gets a contour 1.0 m to its sides (about its true comfort radius, where the
  world's reaction starts), 1.5 m ahead and 0.75 m behind; a sad one (C = 1.13 m) 1.3 / 2.0 /
  1.0 m, a happy one (C = 0.90 m) 0.95 / 1.4 / 0.71 m; one whose ``C_i`` is below the threshold
  (seen from the side or behind: ``v_g`` 0.5 or 0) none. A robot already inside a contour reads 0
  on the beams pointing towards that pedestrian (the others ignore the contour): it is intruding;
- ``gaits`` (K, 3, H, W) in [0, 1]: f_traj's input, for the K nearest visible pedestrians (by their
  present distance), ``poses`` consecutive poses each, the observed ones (the world's gait window
  resampled to the artifact's rate, as ``IntentModel`` feeds it) followed by ``predicted_poses`` of
  intent.pt's forecast (default ``min(T_pred, poses // 2)``), all in the robot frame (gait axes),
  embedded by ``ewarenet.contract.gait_to_image`` / 255 with ``length = poses`` and, by default,
  *without* root-centring (the root path, which the forecast adds, stays in the image). With
  ``image_dtype="uint8"`` the images are stored as 0..255 bytes instead (a quarter of the memory:
  SB3's rollout buffer keeps every observation, 1.4 MB per world step at 244 x 244 x K = 8 in
  bytes, 5.7 MB in float32); the extractors divide by 255 themselves;
- ``gaits_mask`` (K,): 1 where slot k holds a pedestrian (zero images elsewhere);
- ``goal`` (2,): the goal relative to the robot, by default in polar form as CrowdMove feeds it,
  ``(distance in metres, bearing in radians, counter-clockwise from ahead)``; ``goal="cartesian"``:
  the world's robot-frame ``(x ahead, y left)``, metres;
- ``velocity`` (2,): the last command ``[v, w]``;
- ``position`` (2,): the robot's position in the world frame relative to the arena's centre, in
  units of the arena's half-size (the larger half-extent): (0, 0) is the arena's middle, +-1 its
  edges (the paper feeds "the robot's position"; normalised so maps of any size read alike).

CrowdMove (``policy="crowdmove"``): the raw ``scans``, ``goal``, ``velocity``, ``position``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from gymnasium import spaces

from ewarenet.contract import gait_to_image
from ewarenet.navigation.comfort import comfort_exponent, contour_level, gaussian_weights, person_frame
from ewarenet.navigation.intent import gait_to_plane, plane_to_gait, resample_newest

POLICIES = ("ewarenet", "crowdmove")
GOAL_FORMS = ("polar", "cartesian")
POSITION_BOUND = 100.0          # |position| in arena half-sizes: far beyond any episode's reach


@dataclass(frozen=True)
class ObservationConfig:
    """What the policy sees (see the module docstring)."""
    pedestrians: int = 4                 # K: f_traj's slots
    image_size: tuple = (16, 16)         # (H, W); the paper: (244, 244)
    poses: int = 18                      # per pedestrian, observed then predicted
    predicted_poses: int | None = None   # None: min(T_pred, poses // 2)
    center_root: bool = False
    comfort_threshold: float = 0.7       # the contour's value of the comfort field (metres, as C_i)
    comfort_steps: int = 2               # predicted positions carrying a contour, besides the present one
    sigmas: dict | None = None           # the comfort Gaussian's (default Vega's)
    goal: str = "polar"                  # "polar" (distance, bearing) | "cartesian" (x ahead, y left)
    image_dtype: str = "float32"         # "float32" (in [0, 1]) | "uint8" (0..255, a quarter of the memory)

    def __post_init__(self):
        if self.pedestrians < 1 or self.poses < 2 or len(self.image_size) != 2 or min(self.image_size) < 1:
            raise ValueError(f"ObservationConfig: pedestrians >= 1, poses >= 2 and a positive (H, W) image_size "
                             f"needed, got {self.pedestrians}, {self.poses}, {list(self.image_size)}")
        if self.predicted_poses is not None and not 0 <= self.predicted_poses < self.poses:
            raise ValueError(f"ObservationConfig: predicted_poses must be in [0, poses), got {self.predicted_poses}")
        if self.image_dtype not in ("float32", "uint8"):
            raise ValueError(f"ObservationConfig: image_dtype must be 'float32' or 'uint8', got {self.image_dtype!r}")
        if self.goal not in GOAL_FORMS:
            raise ValueError(f"ObservationConfig: goal must be one of {GOAL_FORMS}, got {self.goal!r}")
        if not self.comfort_threshold > 0 or self.comfort_steps < 0:
            raise ValueError(f"ObservationConfig: comfort_threshold > 0 and comfort_steps >= 0 needed, got "
                             f"{self.comfort_threshold}, {self.comfort_steps}")

    def split(self, T_pred: int) -> tuple[int, int]:
        """(observed, predicted) poses for a forecast of ``T_pred`` frames."""
        pred = min(T_pred, self.poses // 2) if self.predicted_poses is None else min(self.predicted_poses, T_pred)
        return self.poses - pred, pred


def policy_space(policy: str, lidar, cfg: ObservationConfig, goal_bound: float) -> spaces.Dict:
    """The Dict space of ``policy``'s observation for a world with ``lidar``."""
    if policy not in POLICIES:
        raise ValueError(f"unknown policy {policy!r} (one of {', '.join(POLICIES)})")
    box = lambda lo, hi, shape: spaces.Box(np.float32(lo), np.float32(hi), shape, np.float32)
    obs = {"scans": box(0.0, lidar.range, (3, lidar.beams)),
           "goal": box(-goal_bound, goal_bound, (2,)) if cfg.goal == "cartesian" else
           spaces.Box(np.array([0.0, -np.pi], np.float32), np.array([goal_bound, np.pi], np.float32)),
           "velocity": box(-POSITION_BOUND, POSITION_BOUND, (2,)),      # [v, w]: any robot's limits
           "position": box(-POSITION_BOUND, POSITION_BOUND, (2,))}
    if policy == "ewarenet":
        shape = (cfg.pedestrians, 3, *map(int, cfg.image_size))
        obs["gaits"] = box(0.0, 1.0, shape) if cfg.image_dtype == "float32" else spaces.Box(0, 255, shape, np.uint8)
        obs["gaits_mask"] = box(0.0, 1.0, (cfg.pedestrians,))
    return spaces.Dict(obs)


def goal_input(goal_xy, form: str) -> np.ndarray:
    """The robot-frame goal ``(x, y)`` as the policy reads it (``ObservationConfig.goal``)."""
    g = np.asarray(goal_xy, dtype=np.float64)
    if form == "cartesian":
        return g.astype(np.float32)
    return np.array([np.hypot(g[0], g[1]), np.arctan2(g[1], g[0])], np.float32)


# --- comfort-shaped scans ---------------------------------------------------------------------------
def contour_ranges(directions, positions, headings, C, threshold: float, sigmas: dict | None = None) -> np.ndarray:
    """For beams from the origin along ``directions`` (B, 2) (unit vectors): the range where each
    first enters the region ``g >= threshold`` of any of the comfort Gaussians at ``positions``
    (M, 2) facing ``headings`` (M,) with multipliers ``C`` (M,); inf where it enters none. A
    contour around the origin: 0 on the beams pointing towards its centre, none on the others.

    In the pedestrian's frame (u ahead, w left) ``g >= threshold`` is
    ``u^2 / (2 s^2) + w^2 / (2 s_s^2) <= L``, ``L = ln(C / threshold)`` (``comfort.comfort_exponent``,
    ``comfort.contour_level``), with ``s`` the front sigma where ``u >= 0`` and the rear one where
    ``u < 0``: along a beam each half is an ellipse's quadratic in the range, cut by the half-plane."""
    d = np.asarray(directions, dtype=float)
    p = np.asarray(positions, dtype=float).reshape(-1, 2)
    h = np.asarray(headings, dtype=float).reshape(-1)
    c = np.asarray(C, dtype=float).reshape(-1)
    out = np.full(len(d), np.inf)
    keep = c > threshold
    if not keep.any():
        return out
    p, h, level = p[keep], h[keep], contour_level(c[keep], threshold)
    # beam origin (the robot) and direction in each pedestrian's frame: (M,) and (B, M)
    u0, w0 = person_frame(-p[:, 0], -p[:, 1], h)
    du, dw = person_frame(d[:, :1], d[:, 1:], h)
    k_front, k_rear, k_side = gaussian_weights(sigmas)
    inside = comfort_exponent(u0, w0, sigmas) <= level                       # (M,)
    first = np.full(du.shape, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        # where the beam is on each half: u(t) = u0 + t du >= 0 (front) or <= 0 (rear)
        t_axis = -u0 / du                                               # (B, M) the beam crosses u = 0
        for k, front in ((k_front, True), (k_rear, False)):
            # the half's exponent along the beam, (u0 + t du)^2 k + (w0 + t dw)^2 k_side - level
            a = du * du * k + dw * dw * k_side
            b = 2 * (u0 * du * k + w0 * dw * k_side)
            c0 = u0 * u0 * k + w0 * w0 * k_side - level
            disc = b ** 2 - 4 * a * c0
            root = np.sqrt(np.maximum(disc, 0.0))
            t1, t2 = (-b - root) / (2 * a), (-b + root) / (2 * a)
            # the half-plane's interval of t along the beam
            on = (u0 >= 0) if front else (u0 <= 0)
            towards = (du > 0) if front else (du < 0)                   # entering the half as t grows
            lo = np.where(on, -np.inf, np.where(towards, t_axis, np.inf))
            hi = np.where(on, np.where(towards | (du == 0), np.inf, t_axis), np.inf)
            start, end = np.maximum(t1, lo), np.minimum(t2, hi)
            hit = (disc >= 0) & (a > 0) & (start <= end) & (end >= 0)
            first = np.minimum(first, np.where(hit, np.maximum(start, 0.0), np.inf))
    # a contour around the robot: 0 towards its centre, ignored elsewhere
    towards_centre = d @ p.T > 0                                        # (B, M)
    first = np.where(inside[None], np.where(towards_centre, 0.0, np.inf), first)
    return np.minimum(out, first.min(axis=1))


def contour_positions(forecast, steps: int):
    """Each visible pedestrian's contour centres: the present one and ``steps`` predicted ones
    (evenly over the forecast, the last included): ``(N, 1 + steps', 2)``."""
    future = forecast.future
    if steps and future.shape[1]:
        pick = np.unique(np.round(np.linspace(0, future.shape[1] - 1, steps + 1)[1:]).astype(int))
        return np.concatenate([forecast.present[:, None], future[:, pick]], axis=1)
    return forecast.present[:, None]


def comfort_scan(scan, angles, forecast, cfg: ObservationConfig) -> np.ndarray:
    """The raw ``scan`` (beams,) at beam ``angles`` (robot frame) with the comfort contours of the
    ``forecast``'s pedestrians min-combined in (never longer than the raw scan)."""
    scan = np.asarray(scan, dtype=np.float32)
    if not len(forecast):
        return scan.copy()
    centres = contour_positions(forecast, cfg.comfort_steps)               # (N, S, 2)
    n, s = centres.shape[:2]
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    ranges = contour_ranges(directions, centres.reshape(-1, 2), np.repeat(forecast.heading, s),
                            np.repeat(forecast.C, s), cfg.comfort_threshold, cfg.sigmas)
    return np.minimum(scan, ranges).astype(np.float32)


# --- f_traj's gait images ---------------------------------------------------------------------------
def trajectory_poses(observed, fps: float, model_fps: float, predicted, n_observed: int, n_predicted: int) -> np.ndarray:
    """``n_observed + n_predicted`` consecutive poses at ``model_fps``: the newest ``n_observed`` of
    the ``observed`` windows (N, window, J, 3) at ``fps``, resampled anchored at the newest frame
    as ``IntentModel`` does (the oldest repeated where the window is shorter), then the first
    ``n_predicted`` frames of ``predicted`` (N, T_pred, J, 3)."""
    g = resample_newest(np.asarray(observed, dtype=np.float32), None, fps, model_fps)[0]
    if g.shape[1] < n_observed:
        g = np.concatenate([np.repeat(g[:, :1], n_observed - g.shape[1], axis=1), g], axis=1)
    parts = [g[:, g.shape[1] - n_observed:]]
    if n_predicted:
        parts.append(np.asarray(predicted, dtype=np.float32)[:, :n_predicted])
    return np.concatenate(parts, axis=1)


def nearest(present, k: int) -> np.ndarray:
    """Indices of the ``k`` pedestrians nearest the robot (the origin), nearest first."""
    return np.argsort(np.hypot(present[:, 0], present[:, 1]), kind="stable")[:k]


def gait_images(raw: dict, forecast, cfg: ObservationConfig, fps: float, model_fps: float, T_pred: int):
    """f_traj's ``(K, 3, H, W)`` images (in [0, 1], or 0..255 bytes with ``image_dtype="uint8"``) and
    ``(K,)`` mask for one world observation."""
    K, (H, W) = cfg.pedestrians, map(int, cfg.image_size)
    images, mask = np.zeros((K, 3, H, W), np.float32), np.zeros(K, np.float32)
    if not len(forecast):
        return images.astype(cfg.image_dtype), mask
    pick = nearest(forecast.present, K)
    observed = np.asarray(raw["gaits"], dtype=np.float32)[forecast.index[pick]]
    # anchored as the forecast: the tracker's present position is the newest root's ground point
    shift = forecast.present[pick] - gait_to_plane(observed[:, -1, 0].astype(float))
    shift3 = plane_to_gait(shift, 0.0).astype(np.float32)[:, None, None]
    n_obs, n_pred = cfg.split(T_pred)
    if n_pred and forecast.gaits is None:
        raise ValueError("the forecast carries no predicted bodies (Forecast.gaits) for f_traj's predicted poses")
    predicted = forecast.gaits[pick] if n_pred else None
    poses = trajectory_poses(observed + shift3, fps, model_fps, predicted, n_obs, n_pred)
    images[:len(pick)] = gait_to_image(poses, (H, W), length=cfg.poses, center_root=cfg.center_root) / 255.0
    mask[:len(pick)] = 1.0
    images = np.clip(images, 0.0, 1.0)
    if cfg.image_dtype == "uint8":
        return np.round(images * 255.0).astype(np.uint8), mask
    return images, mask
