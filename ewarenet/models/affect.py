"""Affective gait features: the posture and movement features of the gait-affect literature, in torch.

The list is STEP's (Bhattacharya et al. 2020, its ``compute_aff_features``) and Randhavane et al.
2019 ("Identifying emotions from walking using affective and deep features"), each computed per
frame and averaged over the gait, as both papers do (they aggregate by the mean only):

- posture: volume of the joints' bounding box (here in the body's frame, so that it is
  view-invariant); angles at the neck between the shoulders, at each shoulder (neck, other
  shoulder), between the vertical and the back (head - root: head inclination), at the neck between
  head and back (spine); distances hand-root and foot-root; areas of the triangles hands-neck and
  feet-root;
- movement: speed, acceleration and jerk magnitudes of the hands, the head and the feet;
- gait: the gait cycle time (Randhavane's "time of one gait cycle") and stride length.

Added here (named in ``FEATURES``): trunk flexion (neck - root against the vertical), the distances
between the feet and between the hands, cadence, walking speed, arm swing, and the facing
direction as (sin, cos) of the heading. Angles are radians.

Where this departs from the papers, and why:
- Scale-free units: lengths are divided by the skeleton's height ``L`` (the chain foot-knee-hip,
  root-spine-neck-head, both legs averaged, mean over frames: bone lengths change with neither
  posture nor view), areas by ``L^2``, the volume by ``L^3``; speeds are ``L/s``, accelerations
  ``L/s^2``, jerks ``L/s^3``. So EWalk's ~0.75-scale gaits and metre-scale walkers agree (STEP
  divides by constants: 1000, 10, 100). Times need the frame rate: ``fps`` (default 30, the rate
  of EWalk, Emotion-Gait and the synthetic walkers).
- Cycle time from frequency, not foot strikes: STEP counts frames between local minima of each
  foot's height, which needs two strikes of one foot (more than a cycle: longer than the
  forecaster's 30-frame windows) and breaks on tracking noise. Here the inter-foot vector ``d(t)``
  (left foot - right foot, horizontal) oscillates once per gait cycle; for a sampled sinusoid
  ``rms(d[t+1] - d[t]) / rms(d - mean d) = 2 sin(w / (2 fps))`` exactly, which gives ``w`` and
  cycle time ``2 pi / w`` (clamped to at most ``MAX_CYCLE_S``), cadence ``w / pi`` steps/s.
- Stride length from the feet's excursion: root-centred data (EWalk, the synthetic cycles) have no
  trajectory, so the distance between consecutive strikes of one foot cannot be measured; the
  stride is twice the step, and the step length the amplitude of ``d(t)`` (``sqrt(2) rms``).
  Walking speed = stride length / cycle time.
- Arm swing: each hand's amplitude (``sqrt(2) rms``) about its shoulder, both hands averaged.

View: every feature above is invariant under rotations about the vertical and translations; the
facing direction (``body_heading``'s rule: forward = up x (right - left) of hips plus shoulders,
heading 0 faces -z, positive turns counter-clockwise about +y), as the circular mean over frames,
lets a classifier predict the view group. 2D gaits (image x, y down) are lifted to (x, -y, 0):
the geometry is then the image plane's, and the heading only front or back.

Short gaits: a derivative needs 2-4 frames; a mean over no frames is 0 (e.g. jerk of a 3-frame gait).
"""
from __future__ import annotations

import math
from typing import List

import torch

# TorchScript cannot read module globals, so the functions below name joints by their canonical
# index (ewarenet.data.skeleton.JOINTS): 0 root, 1 spine, 2 neck, 3 head, 4 / 7 left / right shoulder,
# 6 / 9 hands, 10 / 13 hips, 11 / 14 knees, 12 / 15 feet.
MAX_CYCLE_S = 10.0      # cycle-time ceiling (a gait whose feet do not move); used as a literal below

_MOVING_NAMES = ("left_hand", "right_hand", "head", "left_foot", "right_foot")
FEATURES: tuple[str, ...] = (
    "volume",
    "angle_neck_shoulders", "angle_left_shoulder", "angle_right_shoulder",
    "angle_head_vertical", "angle_head_back", "trunk_flexion",
    "dist_left_hand_root", "dist_right_hand_root", "dist_left_foot_root", "dist_right_foot_root",
    "dist_feet", "dist_hands",
    "area_hands_neck", "area_feet_root",
    *(f"speed_{j}" for j in _MOVING_NAMES),
    *(f"accel_{j}" for j in _MOVING_NAMES),
    *(f"jerk_{j}" for j in _MOVING_NAMES),
    "cycle_time", "cadence", "stride_length", "walking_speed", "arm_swing",
    "heading_sin", "heading_cos",
)
NUM_FEATURES = len(FEATURES)
HEADING = (FEATURES.index("heading_sin"), FEATURES.index("heading_cos"))


def feature_index(names: List[str]) -> List[int]:
    """Positions of ``names`` in ``FEATURES``; an unknown name is an error listing the known ones."""
    bad = [n for n in names if n not in FEATURES]
    if bad:
        raise ValueError(f"unknown affective feature(s) {bad}; known: {', '.join(FEATURES)}")
    return [FEATURES.index(n) for n in names]


def to_xyz(gaits: torch.Tensor) -> torch.Tensor:
    """``(N, T, 16, C)`` -> ``(N, T, 16, 3)`` float32, y up: 2D image gaits (x, y down) become (x, -y, 0)."""
    g = gaits.float()
    if g.size(-1) == 2:
        g = torch.stack([g[..., 0], -g[..., 1], torch.zeros_like(g[..., 0])], -1)
    return g


def angle(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Angle in radians between vectors ``a`` and ``b`` (last axis), atan2-stable; 0 for a zero vector."""
    return torch.atan2(torch.linalg.cross(a, b).norm(p=2, dim=-1), (a * b).sum(-1))


def triangle_area(a: torch.Tensor, b: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
    return 0.5 * torch.linalg.cross(b - a, c - a).norm(p=2, dim=-1)


def body_height(g: torch.Tensor) -> torch.Tensor:
    """``(N, T, 16, 3)`` -> ``(N,)`` skeleton height: foot-knee-hip plus root-spine-neck-head, legs averaged."""
    bones = (g[:, :, [1, 2, 3, 11, 10, 14, 13]] - g[:, :, [0, 1, 2, 12, 11, 15, 14]]).norm(p=2, dim=-1)
    height = bones[..., :3].sum(-1) + 0.5 * bones[..., 3:].sum(-1)     # trunk, then both legs averaged
    return height.mean(1).clamp(min=1e-6)


def _mean_time(x: torch.Tensor) -> torch.Tensor:
    """Mean over axis 1 (time); zeros where there are no frames (a derivative of a too-short gait)."""
    if x.size(1) == 0:
        return torch.zeros([x.size(0)] + list(x.shape[2:]), dtype=x.dtype, device=x.device)
    return x.mean(1)


def _amplitude(x: torch.Tensor) -> torch.Tensor:
    """``(N, T, D)`` -> ``(N,)``: sqrt(2) x rms deviation from the mean over time (a sinusoid's amplitude)."""
    return (2.0 * (x - x.mean(1, keepdim=True)).pow(2).sum(-1).mean(1)).sqrt()


def heading_of(g: torch.Tensor) -> torch.Tensor:
    """``(N, T, 16, 3)`` -> ``(N, 2)``: (sin, cos) of the facing direction, circular mean over frames."""
    across = (g[:, :, 13] - g[:, :, 10]) + (g[:, :, 7] - g[:, :, 4])     # right - left, hips + shoulders
    fx, fz = across[..., 2], -across[..., 0]            # forward = up x across
    # forward = (-sin a, 0, -cos a); each frame counts as a unit vector
    norm = torch.sqrt(fx * fx + fz * fz).clamp(min=1e-12)
    s, c = (-fx / norm).mean(1), (-fz / norm).mean(1)
    r = torch.sqrt(s * s + c * c).clamp(min=1e-12)
    return torch.stack([s / r, c / r], -1)


def gait_cycle(g: torch.Tensor, fps: float) -> torch.Tensor:
    """``(N, T, 16, 3)`` -> ``(N, 2)``: (cycle time in s, step length in gait units) from the
    horizontal inter-foot vector (see the module docstring)."""
    d3 = g[:, :, 12] - g[:, :, 15]
    d = torch.stack([d3[..., 0], d3[..., 2]], -1)
    amplitude = _amplitude(d)
    step = _mean_time((d[:, 1:] - d[:, :-1]).pow(2).sum(-1)).sqrt()
    rms = (0.5 * amplitude * amplitude).sqrt().clamp(min=1e-12)
    w = 2.0 * fps * torch.asin((0.5 * step / rms).clamp(max=1.0))
    w = w.clamp(min=2.0 * math.pi / 10.0)      # MAX_CYCLE_S
    return torch.stack([2.0 * math.pi / w, amplitude], -1)


def _derivative_magnitudes(p: torch.Tensor, fps: float, scale: torch.Tensor) -> List[torch.Tensor]:
    """``p`` (N, T, J, 3) -> [speed, acceleration, jerk] means over time, each ``(N, J)``, in scale/s^k."""
    out: List[torch.Tensor] = []
    rate = 1.0
    for _ in range(3):
        p = p[:, 1:] - p[:, :-1]
        rate = rate * fps
        out.append(_mean_time(p.norm(p=2, dim=-1)) * rate / scale[:, None])
    return out


def affective_features(gaits: torch.Tensor, fps: float = 30.0) -> torch.Tensor:
    """``(N, T, 16, C)`` gaits -> ``(N, NUM_FEATURES)`` float32 features in ``FEATURES`` order."""
    g = to_xyz(gaits)
    L = body_height(g)
    root, spine, neck, head = g[:, :, 0], g[:, :, 1], g[:, :, 2], g[:, :, 3]
    l_shoulder, l_hand, r_shoulder, r_hand = g[:, :, 4], g[:, :, 6], g[:, :, 7], g[:, :, 9]
    l_foot, r_foot = g[:, :, 12], g[:, :, 15]
    up = torch.zeros_like(root)
    up[..., 1] = 1.0
    # the bounding box in the body's own frame (x across, z forward): STEP's axis-aligned box would change with the view
    sin_cos = heading_of(g)
    s, c = sin_cos[:, 0, None, None], sin_cos[:, 1, None, None]
    body = torch.stack([c * g[..., 0] - s * g[..., 2], g[..., 1], s * g[..., 0] + c * g[..., 2]], -1)
    span = body.amax(2) - body.amin(2)
    per_frame = [
        span.prod(-1) / L[:, None] ** 3,
        angle(l_shoulder - neck, r_shoulder - neck),
        angle(neck - l_shoulder, r_shoulder - l_shoulder),
        angle(neck - r_shoulder, l_shoulder - r_shoulder),
        angle(head - root, up),
        angle(head - neck, spine - neck),
        angle(neck - root, up),
    ]
    for a, b in ((l_hand, root), (r_hand, root), (l_foot, root), (r_foot, root), (l_foot, r_foot), (l_hand, r_hand)):
        per_frame.append((a - b).norm(p=2, dim=-1) / L[:, None])
    per_frame.append(triangle_area(l_hand, neck, r_hand) / L[:, None] ** 2)
    per_frame.append(triangle_area(l_foot, root, r_foot) / L[:, None] ** 2)
    posture = torch.stack(per_frame, -1).mean(1)

    # hands, head, feet: the order of the speed_* / accel_* / jerk_* features
    speed, accel, jerk = _derivative_magnitudes(g[:, :, [6, 9, 3, 12, 15]], fps, L)
    cycle = gait_cycle(g, fps)
    cycle_time, stride = cycle[:, 0], 2.0 * cycle[:, 1] / L
    arm_swing = 0.5 * (_amplitude(l_hand - l_shoulder) + _amplitude(r_hand - r_shoulder)) / L
    gait = torch.stack([cycle_time, 2.0 / cycle_time, stride, stride / cycle_time, arm_swing], -1)
    return torch.cat([posture, speed, accel, jerk, gait, sin_cos], -1)


def gait_features(gaits: torch.Tensor, gait_length: int, center_root: bool, fps: float) -> torch.Tensor:
    """What the affective models compute on their input: gaits longer than ``gait_length`` are
    centre-cropped to it (as ``fit_length`` does); shorter ones are *not* looped (the seam would be a
    jump that the speed, acceleration and jerk would count as motion: means over the frames there
    are equal those over a loop without its seams); ``center_root`` subtracts the root per frame."""
    t = gaits.size(1)
    if t > gait_length:
        start = (t - gait_length) // 2
        gaits = gaits[:, start:start + gait_length]
    if center_root:
        gaits = gaits - gaits[:, :, :1]
    return affective_features(gaits, fps)
