"""``intent.pt`` (or ``intent.onnx``) in the loop: loaded through the consumer contract, one call
for all pedestrians at once, its outputs turned into the world's terms (paths on the ground plane,
comfort spaces).

Frames. Gaits are the canonical 16 joints in metres with y up (the artifact's manifest), in the
camera's frame the training data use: NTU's Kinect camera space, z away from the camera, x to its
left, y up, where a walker at heading 0 faces -z, towards the camera (view group 0, v_g = 1). So
a camera (the robot) looking along its X with Y to its left sees ``z = X``, ``x = Y``
(``plane_to_gait`` / ``gait_to_plane``; (z, x) is counter-clockwise seen from above, as (X, Y) is).
Feed the gaits in the robot's frame: the view group the artifact returns is relative to whoever
looks, and only this mapping makes a pedestrian walking at the robot view group 0.

Timing. The caller's gait windows come at their own frame rate (``fps``, the body model's); they
are resampled to the artifact's ``fps`` as training resampled (``ewarenet.contract.resample``),
anchored at the newest frame (time reversed around the call: ``resample`` keeps frame 0 and may drop
the end of the span, and the newest pose is the one a prediction must start from), and the last
``T_obs`` frames are fed. A window shorter than ``T_obs`` frames at the artifact's rate
fails at construction, naming ``T_obs`` (an artifact that does not fit the world is refused at
load, not mid-episode).

The world's body model (``body.py``, scenario key ``body``) builds each pedestrian's gait window
from a gait library: ``IntentModel.for_world(path, env.unwrapped.scenario)`` takes its fps and
window and checks the manifest against them (``check_fit``: artifact, C, skeleton, fps, T_obs).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ewarenet.contract import CANONICAL_JOINTS, load, require, resample
from ewarenet.navigation.comfort import comfort_multiplier, heading_from_motion


def gait_to_plane(points) -> np.ndarray:
    """Gait coordinates ``(..., 3)`` (x left, y up, z ahead) -> ground plane ``(..., 2)`` (X, Y) = (z, x)."""
    p = np.asarray(points)
    return np.stack([p[..., 2], p[..., 0]], axis=-1)


def plane_to_gait(xy, height=0.0) -> np.ndarray:
    """Ground plane ``(..., 2)`` (X, Y) -> gait coordinates ``(..., 3)`` (x = Y, y = ``height``, z = X)."""
    p = np.asarray(xy, dtype=float)
    return np.stack([p[..., 1], np.broadcast_to(height, p.shape[:-1]), p[..., 0]], axis=-1)


@dataclass
class IntentPrediction:
    """One call's results for N pedestrians: the artifact's outputs and ``future_xy`` (N, T_pred, 2),
    the predicted root path on the ground plane at ``dt`` seconds per frame."""
    emotion_probs: np.ndarray
    view_group_probs: np.ndarray
    future: np.ndarray
    future_xy: np.ndarray
    dt: float

    def comfort(self, present_xy, velocity=None, fallback=0.0):
        """Comfort spaces on the present and the predicted positions: ``(positions (N, 1 + T_pred, 2),
        headings (N,), C_i (N,))`` for ``comfort.comfort_field`` (heading from the predicted motion)."""
        present = np.asarray(present_xy, dtype=float)
        heading = heading_from_motion(present, self.future_xy, velocity, fallback)
        positions = np.concatenate([present[:, None], self.future_xy], axis=1)
        return positions, heading[:, None], comfort_multiplier(self.emotion_probs, self.view_group_probs)[:, None]


class IntentModel:
    """``IntentModel(path, fps=10, window=11)``: an intent artifact for gait windows of ``window``
    frames at ``fps`` (None: the shortest that covers ``T_obs``); ``predict(gaits)`` batches all
    pedestrians into one call."""

    def __init__(self, path: str | Path, fps: float, window: int | None = None, providers: list[str] | None = None,
                 joints: tuple = CANONICAL_JOINTS):
        self.artifact = load(path, providers=providers)
        self.window = check_fit(self.artifact.manifest, str(path), fps, window, joints)
        m = self.artifact.manifest
        self.T_obs, self.T_pred, self.model_fps = m["T_obs"], m["T_pred"], float(m["fps"])
        self.fps = float(fps)

    @classmethod
    def for_world(cls, path: str | Path, scenario, providers: list[str] | None = None) -> "IntentModel":
        """The artifact for a world's bodies (``scenario.body``: fps, window; the canonical joints)."""
        b = scenario.body
        if b.library is None:
            raise ValueError(f"scenario {scenario.name}: body.library is null, so the world has no gaits to feed "
                             f"{path}; set body.library to a .npz gait file (e.g. a run's export/gait_library.npz)")
        return cls(path, b.fps, b.window, providers)

    def predict(self, gaits, mask=None) -> IntentPrediction:
        """``gaits`` (N, window, 16, 3) at ``fps`` (``mask`` (N, window, 16), True where observed)."""
        g = np.asarray(gaits)
        if g.ndim != 4 or g.shape[1:] != (self.window, 16, 3):
            raise ValueError(f"gait windows must be (N, {self.window}, 16, 3), got {list(g.shape)}")
        if mask is None:
            mask = np.ones(g.shape[:3], bool)
        g, mask = resample_newest(g, mask, self.fps, self.model_fps)
        out = self.artifact.predict(g[:, -self.T_obs:], mask=mask[:, -self.T_obs:])
        return IntentPrediction(out["emotion_probs"], out["view_group_probs"], out["future"],
                                gait_to_plane(out["future"][:, :, 0]), 1.0 / self.model_fps)


def check_fit(manifest: dict, where: str, fps: float, window: int | None, joints: tuple = CANONICAL_JOINTS,
              channels: int = 3) -> int:
    """Whether an intent artifact's (validated) ``manifest`` fits a world whose bodies give gait windows of
    ``window`` frames (None: the shortest that covers ``T_obs``) at ``fps`` on ``joints`` with ``channels``
    coordinates; returns the window. Fails with a ValueError naming the manifest field: ``artifact``,
    ``C``, ``skeleton`` (names and order), ``fps`` (the window at ``fps``, resampled to it, must still
    hold ``T_obs`` frames; any rate resampling covers is fine) or ``T_obs``."""
    require(manifest, where, artifact="intent", C=channels)
    have_joints = tuple(manifest["skeleton"]["joints"])
    if have_joints != tuple(joints):
        diff = next((i for i, (a, b) in enumerate(zip(have_joints, joints)) if a != b), min(len(have_joints), len(joints)))
        raise ValueError(f"{where}: manifest field skeleton.joints does not match the world's bodies: "
                         f"{len(have_joints)} joints vs the world's {len(joints)}, first difference at index {diff} "
                         f"({have_joints[diff] if diff < len(have_joints) else None!r} vs "
                         f"{joints[diff] if diff < len(joints) else None!r})")
    T_obs, model_fps = manifest["T_obs"], manifest["fps"]
    if not isinstance(model_fps, (int, float)) or isinstance(model_fps, bool) or not model_fps > 0:
        raise ValueError(f"{where}: manifest field fps must be a positive frame rate to resample the world's "
                         f"{float(fps):g} fps gaits to, got {model_fps!r}")
    model_fps, fps = float(model_fps), float(fps)
    # None: the shortest window at fps that spans T_obs frames at the artifact's rate
    shortest = math.ceil((T_obs - 1) * fps / model_fps - 1e-9) + 1
    window = shortest if window is None else int(window)
    have = _frames_after_resampling(window, fps, model_fps)
    if have < T_obs:
        raise ValueError(f"{where}: the artifact needs T_obs = {T_obs} frames at {model_fps:g} fps "
                         f"({T_obs / model_fps:.2f} s); the world's gait window of {window} frames "
                         f"at {fps:g} fps gives {have} (manifest fields T_obs and fps; the world's body.window "
                         f"must be at least {shortest} at {fps:g} fps)")
    return window


def constant_velocity(history, dt: float, steps: int, step_dt: float | None = None) -> np.ndarray:
    """The ablation's predictor: each path ``history`` (N, H, 2) at ``dt`` s per frame, continued
    for ``steps`` frames of ``step_dt`` (default ``dt``) at its mean velocity over the window
    (``(h[-1] - h[0]) / ((H - 1) dt)``: steadier than the last difference). Returns (N, steps, 2)."""
    h = np.asarray(history, dtype=float)
    if h.ndim != 3 or h.shape[2] != 2 or h.shape[1] < 2:
        raise ValueError(f"history must be (N, H >= 2, 2), got {list(h.shape)}")
    velocity = window_velocity(h, dt)
    ahead = np.arange(1, steps + 1) * (dt if step_dt is None else step_dt)
    return h[:, -1, None] + ahead[None, :, None] * velocity[:, None]


def resample_newest(gaits, mask, fps: float, model_fps: float):
    """``ewarenet.contract.resample`` anchored at the newest frame (time reversed around the call:
    ``resample`` keeps frame 0, and the newest pose is the one a prediction starts from); ``mask``
    may be None."""
    g, m = resample(np.asarray(gaits)[:, ::-1], None if mask is None else np.asarray(mask)[:, ::-1], fps, model_fps)
    return g[:, ::-1].astype(np.float32), None if m is None else m[:, ::-1]       # the world's gaits: float32


def window_velocity(windows, dt: float) -> np.ndarray:
    """Each observed window's (N, H, 2) mean velocity at ``dt`` s per frame, ``(h[-1] - h[0]) / ((H - 1) dt)``."""
    w = np.asarray(windows, dtype=float)
    return (w[:, -1] - w[:, 0]) / ((w.shape[1] - 1) * dt)


def _frames_after_resampling(frames: int, src: float, dst: float) -> int:
    """How many frames ``resample`` makes of ``frames`` at ``src`` fps, at ``dst`` fps."""
    probe = np.zeros((1, frames, 1, 1))
    return resample(probe, None, src, dst)[0].shape[1]
