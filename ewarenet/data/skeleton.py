"""The canonical 16-joint skeleton (the Emotion-Gait order of ProxEmo and STEP) and its geometry.

Every dataset is mapped onto this layout; gaits are ``(..., T, 16, C)`` arrays with y up.
Facing convention (EWalk's): a subject at heading 0 faces -z with its left side at -x.
A heading or view angle ``a`` (degrees) is a rotation by ``a`` about +y (right-hand rule,
counter-clockwise seen from above): the canonical forward (0, 0, -1) turns to (-sin a, 0, -cos a).

numpy only: readers and the synthetic walkers use this module without importing torch.
"""
from __future__ import annotations

import numpy as np

from ewarenet.contract.layouts import CANONICAL_JOINTS, CANONICAL_PARENTS, COCO17, NTU25, to_canonical

# The layout (names, parents) and every source skeleton's map onto it are defined once, in the
# consumer contract (``contract.layouts``, numpy only); the names and functions here are views of it.
JOINTS: tuple[str, ...] = CANONICAL_JOINTS
NUM_JOINTS = len(JOINTS)
JOINT_INDEX = {name: i for i, name in enumerate(JOINTS)}
PARENTS: tuple[int, ...] = CANONICAL_PARENTS
BONES: tuple[tuple[int, int], ...] = tuple((c, p) for c, p in enumerate(PARENTS) if p >= 0)
MIRROR_PAIRS: tuple[tuple[int, int], ...] = ((4, 7), (5, 8), (6, 9), (10, 13), (11, 14), (12, 15))
# index permutation that swaps left and right (use with a reflection x -> -x)
MIRROR_PERMUTATION: tuple[int, ...] = tuple(
    dict([p for p in MIRROR_PAIRS] + [p[::-1] for p in MIRROR_PAIRS]).get(i, i) for i in range(NUM_JOINTS)
)

# The paper's emotion order; every dataset maps its own integers into it by configuration.
EMOTIONS: tuple[str, ...] = ("happy", "sad", "angry", "neutral")
NUM_EMOTIONS = len(EMOTIONS)

NTU25_NAMES: tuple[str, ...] = NTU25.joints
# NTU RGB+D (Kinect v2, 25 joints) -> canonical is a direct pick, no derived joints needed.
NTU25_TO_CANONICAL: tuple[int, ...] = tuple(NTU25.index[NTU25.to_canonical[j]] for j in JOINTS)
# COCO-17 as PoseTrack annotates it (head_bottom / head_top where COCO has the eyes): limbs picked,
# trunk and head derived.
COCO17_NAMES: tuple[str, ...] = COCO17.joints
COCO17_LIMBS: dict[int, int] = {  # canonical index -> COCO index, for the joints picked as they are
    JOINT_INDEX[j]: COCO17.index[rule] for j, rule in COCO17.to_canonical.items() if isinstance(rule, str)}


def from_ntu25(joints: np.ndarray, tracking_state: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """``(..., 25, C)`` Kinect joints -> ``(..., 16, C)`` float32; tracking state 0 (not tracked) ->
    unobserved in the mask (None without ``tracking_state``). Untracked joints keep their values:
    Kinect's estimate is still there, the mask says not to trust it."""
    joints = np.asarray(joints)
    if joints.shape[-2] != 25:
        raise ValueError(f"expected 25 NTU joints on axis -2, got shape {joints.shape}")
    seen = None if tracking_state is None else np.asarray(tracking_state) > 0
    gait, mask = to_canonical(joints, seen, NTU25, fill=None)
    return gait, None if tracking_state is None else mask


def from_coco17(keypoints: np.ndarray, visible: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(..., 17, C)`` PoseTrack/COCO keypoints + visibility -> ``(..., 16, C)`` and a mask.

    root = mean(hips), neck = mean(shoulders), spine = mean(root, neck), observed only where all
    their sources are; head = mean(head_bottom, head_top), falling back to head_top, then
    head_bottom, then the nose. Unobserved joints are set to 0 so no NaN leaks downstream; read the mask.
    """
    kp = np.asarray(keypoints, dtype=np.float32)
    vis = np.asarray(visible).astype(bool)
    if kp.shape[-2] != 17 or vis.shape != kp.shape[:-1]:
        raise ValueError(f"expected (..., 17, C) keypoints and (..., 17) visibility, got {kp.shape}, {vis.shape}")
    return to_canonical(kp, vis, COCO17)


def rotation_y(angle_deg: np.ndarray | float) -> np.ndarray:
    """Rotation matrices about +y, ``(..., 3, 3)``, for row vectors: ``p @ R.swapaxes(-1, -2)``."""
    a = np.deg2rad(np.asarray(angle_deg, dtype=np.float64))
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def rotate_y(gait: np.ndarray, angle_deg: np.ndarray | float, origin: np.ndarray | None = None) -> np.ndarray:
    """Rotate ``(..., T, J, 3)`` gaits about the vertical axis through ``origin`` (default: the
    origin of coordinates). ``angle_deg`` is a scalar or one angle per leading index."""
    g = np.asarray(gait, dtype=np.float32)
    R = rotation_y(angle_deg).astype(np.float32)  # (..., 3, 3) or (3, 3)
    R = R.reshape(R.shape[:-2] + (1, 1, 3, 3))     # broadcast over T and J
    o = np.zeros(3, np.float32) if origin is None else np.asarray(origin, np.float32)
    return (np.squeeze(R @ (g - o)[..., None], -1) + o).astype(np.float32)


def root_centre(gait: np.ndarray) -> np.ndarray:
    """Subtract the root joint in every frame (EWalk's convention; erases the trajectory)."""
    g = np.asarray(gait, dtype=np.float32)
    return g - g[..., :1, :]


def body_heading(gait: np.ndarray) -> np.ndarray:
    """Heading in degrees [0, 360) per frame, from the hips and shoulders: forward = up x (right - left)."""
    g = np.asarray(gait, dtype=np.float64)
    across = (g[..., 13, :] - g[..., 10, :]) + (g[..., 7, :] - g[..., 4, :])
    # up x v for up = (0, 1, 0): (v_z, 0, -v_x)
    fx, fz = across[..., 2], -across[..., 0]
    return np.rad2deg(np.arctan2(-fx, -fz)) % 360.0


def motion_heading(gait: np.ndarray, min_displacement: float = 1e-3) -> np.ndarray:
    """Heading in degrees [0, 360) of the root's overall displacement over the gait ``(..., T, J, 3)``.
    NaN where the root moved less than ``min_displacement`` (a pedestrian standing still)."""
    g = np.asarray(gait, dtype=np.float64)
    d = g[..., -1, 0, :] - g[..., 0, 0, :]
    h = np.rad2deg(np.arctan2(-d[..., 0], -d[..., 2])) % 360.0
    return np.where(np.hypot(d[..., 0], d[..., 2]) >= min_displacement, h, np.nan)


def bone_lengths(gait: np.ndarray) -> np.ndarray:
    """``(..., T, J, C)`` -> ``(..., T, 15)`` lengths of the bones in ``BONES`` order."""
    g = np.asarray(gait, dtype=np.float64)
    child = [c for c, _ in BONES]
    parent = [p for _, p in BONES]
    return np.linalg.norm(g[..., child, :] - g[..., parent, :], axis=-1)


def mirror(gait: np.ndarray) -> np.ndarray:
    """Left-right mirror: reflect x and swap the mirror pairs (a valid gait of the same emotion)."""
    g = np.array(gait, dtype=np.float32, copy=True)[..., list(MIRROR_PERMUTATION), :]
    g[..., 0] *= -1
    return g
