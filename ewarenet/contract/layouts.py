"""Skeleton layouts by name, and their name-to-name maps onto the canonical 16 joints (numpy only).

A layout, as pyskl's named graphs, is the source's joint names in the source's order, each joint's
parent (a tree: the bones to draw) and its centre (the joint the tree hangs from). ``LAYOUTS``:

- ``canonical16``: the project's skeleton (Emotion-Gait order, centre ``root``); every artifact
  takes gaits in this order (its manifest's ``skeleton``).
- ``ntu25``: Kinect v2 as NTU RGB+D stores it (the SDK's joint hierarchy, centre ``SpineBase``).
- ``coco17``: COCO-17 as PoseTrack annotates it: ``head_bottom`` / ``head_top`` where COCO has
  the eyes (the tree is pyskl's ``coco`` graph, centre ``nose``).
- ``mediapipe33``: MediaPipe Pose (BlazePose) landmarks 0-32, named as its ``PoseLandmark`` enum
  in lower case; the tree is its drawing connections without the loops, plus nose-shoulder and
  nose-mouth links as pyskl's ``coco`` graph has (centre ``nose``).

``layout.to_canonical`` maps every canonical joint to a rule over the layout's joint names:
a name (picked), ``Mean(a, b, ...)`` (observed only where all of its parts are) or
``First(a, b, ...)`` (per element the first alternative that is observed; observed where any is).
Rules nest, e.g. spine = ``Mean(Mean(hips), Mean(shoulders))``.

``to_canonical(points, mask, layout)`` applies a table. It renames and derives joints only: units
and axes stay the source's. Canonical 3D gaits are metres with y up (the artifacts' manifests say
``units``); MediaPipe's world landmarks have y down, image keypoints are pixels with y down.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Union

import numpy as np


class Mean(tuple):
    """The mean of its parts; observed only where every part is."""

    def __new__(cls, *parts: "Rule"):
        return super().__new__(cls, parts)

    def __repr__(self) -> str:
        return "Mean" + tuple.__repr__(self)


class First(tuple):
    """Per element, the first alternative that is observed; observed where any of them is."""

    def __new__(cls, *alternatives: "Rule"):
        return super().__new__(cls, alternatives)

    def __repr__(self) -> str:
        return "First" + tuple.__repr__(self)


Rule = Union[str, Mean, First]


def _names(rule: Rule) -> set[str]:
    return {rule} if isinstance(rule, str) else set().union(*map(_names, rule))


@dataclass(frozen=True)
class Layout:
    name: str
    joints: tuple[str, ...]
    parents: tuple[int, ...]              # index of each joint's parent; -1 for the centre
    to_canonical: Mapping[str, Rule]      # canonical joint -> rule over ``joints``

    def __post_init__(self):
        # a typo in a table fails at import, naming the layout and the joint
        if len(set(self.joints)) != len(self.joints) or len(self.parents) != len(self.joints):
            raise ValueError(f"layout {self.name}: joint names must be unique, one parent each")
        if self.parents.count(-1) != 1:
            raise ValueError(f"layout {self.name}: exactly one joint (the centre) has no parent")
        missing = set(CANONICAL_JOINTS) - set(self.to_canonical)
        unknown = set().union(*map(_names, self.to_canonical.values())) - set(self.joints)
        if missing or unknown:
            raise ValueError(f"layout {self.name}: canonical joints without a rule {sorted(missing)}, "
                             f"rules naming unknown joints {sorted(unknown)}")

    @property
    def num_joints(self) -> int:
        return len(self.joints)

    @property
    def index(self) -> dict[str, int]:
        return {n: i for i, n in enumerate(self.joints)}

    @cached_property
    def picks(self) -> tuple[int, ...] | None:
        """The source index of every canonical joint where every rule is a plain name (a pick, as
        NTU-25's), else None: ``to_canonical`` then gathers all joints at once."""
        if not all(isinstance(self.to_canonical[j], str) for j in CANONICAL_JOINTS):
            return None
        return tuple(self.index[self.to_canonical[j]] for j in CANONICAL_JOINTS)

    @property
    def centre(self) -> str:
        return self.joints[self.parents.index(-1)]

    @property
    def edges(self) -> tuple[tuple[int, int], ...]:
        """Bones as (child, parent) index pairs."""
        return tuple((c, p) for c, p in enumerate(self.parents) if p >= 0)


def _tree(*pairs: tuple[str, str | None]) -> tuple[tuple[str, ...], tuple[int, ...]]:
    """(joint, parent name) pairs in the source's order -> names and parent indices."""
    names = tuple(n for n, _ in pairs)
    return names, tuple(-1 if p is None else names.index(p) for _, p in pairs)


def _sides(*pairs: tuple[str, str]) -> tuple[tuple[str, str], ...]:
    """``("{s}_elbow", "{s}_shoulder")`` -> the left, then the right joint (COCO's and MediaPipe's order)."""
    return tuple((j.format(s=s), p.format(s=s)) for j, p in pairs for s in ("left", "right"))


CANONICAL_JOINTS, CANONICAL_PARENTS = _tree(
    ("root", None), ("spine", "root"), ("neck", "spine"), ("head", "neck"),
    ("left_shoulder", "neck"), ("left_elbow", "left_shoulder"), ("left_hand", "left_elbow"),
    ("right_shoulder", "neck"), ("right_elbow", "right_shoulder"), ("right_hand", "right_elbow"),
    ("left_hip", "root"), ("left_knee", "left_hip"), ("left_foot", "left_knee"),
    ("right_hip", "root"), ("right_knee", "right_hip"), ("right_foot", "right_knee"),
)

CANONICAL16 = Layout("canonical16", CANONICAL_JOINTS, CANONICAL_PARENTS, {j: j for j in CANONICAL_JOINTS})

_NTU_JOINTS, _NTU_PARENTS = _tree(
    ("SpineBase", None), ("SpineMid", "SpineBase"), ("Neck", "SpineShoulder"), ("Head", "Neck"),
    ("ShoulderLeft", "SpineShoulder"), ("ElbowLeft", "ShoulderLeft"), ("WristLeft", "ElbowLeft"),
    ("HandLeft", "WristLeft"),
    ("ShoulderRight", "SpineShoulder"), ("ElbowRight", "ShoulderRight"), ("WristRight", "ElbowRight"),
    ("HandRight", "WristRight"),
    ("HipLeft", "SpineBase"), ("KneeLeft", "HipLeft"), ("AnkleLeft", "KneeLeft"), ("FootLeft", "AnkleLeft"),
    ("HipRight", "SpineBase"), ("KneeRight", "HipRight"), ("AnkleRight", "KneeRight"), ("FootRight", "AnkleRight"),
    ("SpineShoulder", "SpineMid"), ("HandTipLeft", "HandLeft"), ("ThumbLeft", "WristLeft"),
    ("HandTipRight", "HandRight"), ("ThumbRight", "WristRight"),
)
# Kinect has every canonical joint: neck is SpineShoulder (between the shoulders, as canonical's
# neck is), the hands are the wrists and the feet the ankles, as for COCO.
NTU25 = Layout("ntu25", _NTU_JOINTS, _NTU_PARENTS, {
    "root": "SpineBase", "spine": "SpineMid", "neck": "SpineShoulder", "head": "Head",
    **{f"{s.lower()}_{c}": f"{k}{s}" for s in ("Left", "Right") for c, k in (
        ("shoulder", "Shoulder"), ("elbow", "Elbow"), ("hand", "Wrist"),
        ("hip", "Hip"), ("knee", "Knee"), ("foot", "Ankle"))},
})

# COCO-style sources lack the trunk: it is derived the same way for all of them
_HIPS, _SHOULDERS = Mean("left_hip", "right_hip"), Mean("left_shoulder", "right_shoulder")
_COCO_STYLE = {
    "root": _HIPS, "spine": Mean(_HIPS, _SHOULDERS), "neck": _SHOULDERS,
    **{f"{s}_{c}": f"{s}_{k}" for s in ("left", "right") for c, k in (
        ("shoulder", "shoulder"), ("elbow", "elbow"), ("hand", "wrist"),
        ("hip", "hip"), ("knee", "knee"), ("foot", "ankle"))},
}
_LIMBS = (("{s}_elbow", "{s}_shoulder"), ("{s}_wrist", "{s}_elbow"))
_LEGS = (("{s}_knee", "{s}_hip"), ("{s}_ankle", "{s}_knee"))

_COCO_JOINTS, _COCO_PARENTS = _tree(
    ("nose", None), ("head_bottom", "nose"), ("head_top", "nose"),
    *_sides(("{s}_ear", "nose"), ("{s}_shoulder", "nose"), *_LIMBS, ("{s}_hip", "{s}_shoulder"), *_LEGS),
)
COCO17 = Layout("coco17", _COCO_JOINTS, _COCO_PARENTS, {
    **_COCO_STYLE,
    # the centre of the head; where only one end is seen that end, else the nose
    "head": First(Mean("head_bottom", "head_top"), "head_top", "head_bottom", "nose"),
})

_MP_JOINTS, _MP_PARENTS = _tree(
    ("nose", None),
    ("left_eye_inner", "nose"), ("left_eye", "left_eye_inner"), ("left_eye_outer", "left_eye"),
    ("right_eye_inner", "nose"), ("right_eye", "right_eye_inner"), ("right_eye_outer", "right_eye"),
    ("left_ear", "left_eye_outer"), ("right_ear", "right_eye_outer"), ("mouth_left", "nose"), ("mouth_right", "nose"),
    *_sides(("{s}_shoulder", "nose"), *_LIMBS, ("{s}_pinky", "{s}_wrist"), ("{s}_index", "{s}_wrist"),
            ("{s}_thumb", "{s}_wrist"), ("{s}_hip", "{s}_shoulder"), *_LEGS, ("{s}_heel", "{s}_ankle"),
            ("{s}_foot_index", "{s}_ankle")),
)
MEDIAPIPE33 = Layout("mediapipe33", _MP_JOINTS, _MP_PARENTS, {
    **_COCO_STYLE,
    # the ears flank the head's centre; the eyes, then the nose, stand in when an ear is hidden
    "head": First(Mean("left_ear", "right_ear"), Mean("left_eye", "right_eye"), "nose"),
})

LAYOUTS: dict[str, Layout] = {lay.name: lay for lay in (CANONICAL16, NTU25, COCO17, MEDIAPIPE33)}


def get_layout(layout: str | Layout) -> Layout:
    if isinstance(layout, Layout):
        return layout
    if layout not in LAYOUTS:
        raise ValueError(f"unknown skeleton layout {layout!r}; known: {', '.join(LAYOUTS)}")
    return LAYOUTS[layout]


def _apply(rule: Rule, points: np.ndarray, seen: np.ndarray, index: dict[str, int]):
    """One rule -> (value ``(..., C)``, observed ``(...)``)."""
    if isinstance(rule, str):
        return points[..., index[rule], :], seen[..., index[rule]]
    parts = [_apply(r, points, seen, index) for r in rule]
    if isinstance(rule, Mean):
        total = parts[0][0]
        for value, _ in parts[1:]:
            total = total + value
        return total / len(parts), np.logical_and.reduce([s for _, s in parts])
    value = parts[-1][0]                      # First: fold from the last alternative back
    for v, s in reversed(parts[:-1]):
        value = np.where(s[..., None], v, value)
    return value, np.logical_or.reduce([s for _, s in parts])


def to_canonical(points: np.ndarray, mask: np.ndarray | None, layout: str | Layout, *,
                 fill: float | None = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``(..., J, C)`` points of ``layout`` (+ mask ``(..., J)``, True / nonzero where observed,
    None: all observed) -> canonical gaits ``(..., 16, C)`` float32 and their mask.

    ``fill`` is written at unobserved canonical joints (so no NaN leaks downstream); None keeps
    what the rule computed from the unobserved sources.
    """
    lay = get_layout(layout)
    pts = np.asarray(points, dtype=np.float32)
    if pts.ndim < 2 or pts.shape[-2] != lay.num_joints:
        raise ValueError(f"layout {lay.name} has {lay.num_joints} joints: expected points (..., "
                         f"{lay.num_joints}, C), got shape {pts.shape}")
    seen = np.ones(pts.shape[:-1], bool) if mask is None else np.asarray(mask).astype(bool)
    if seen.shape != pts.shape[:-1]:
        raise ValueError(f"layout {lay.name}: mask must have shape {pts.shape[:-1]} (points without C), "
                         f"got {seen.shape}")
    if lay.picks is not None:                 # one gather; the same values as the rules one by one
        out, out_seen = pts[..., lay.picks, :], seen[..., lay.picks]
    else:
        out = np.empty(pts.shape[:-2] + (len(CANONICAL_JOINTS), pts.shape[-1]), np.float32)
        out_seen = np.empty(out.shape[:-1], bool)
        index = lay.index
        for j, name in enumerate(CANONICAL_JOINTS):
            out[..., j, :], out_seen[..., j] = _apply(lay.to_canonical[name], pts, seen, index)
    if fill is not None:
        out[~out_seen] = fill
    return out, out_seen
