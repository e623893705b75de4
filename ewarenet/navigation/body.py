"""Full-body pedestrians: a walking cycle from a gait library carried along each simulated path.

Library. Any gait file in the project's ``.npz`` format (``gaits`` (N, T, 16, 3) metres, y up, in
the canonical joint order; optional ``mask`` (N, T, 16), ``length`` (N,), ``emotion`` (N,),
``fps`` ()), read by the consumer contract's ``read_gait_arrays`` (the one reader of the format,
also behind the training readers); a missing file or a missing / wrong-shaped array fails naming
the file and the array. The training
package's export writes one of synthetic emotional walkers as ``export/gait_library.npz``
(``scripts/gait_library.py`` for older runs).

Cycle extraction (``extract_cycle``), per library gait, on the ground plane (X, Y) = (z, x) (the
camera's axes, ``intent.py``):

- period P (frames): the first strong peak of the normalised autocorrelation of the feet's
  separation along the walking direction, ``s(t) = (left_foot - right_foot) . d``, which repeats
  once per gait cycle (two steps), refined by a parabola through the peak;
- travel q(t): the root's ground position averaged over one period (a centred moving average:
  the root's sway and surge within a cycle stay in the pose, its forward travel goes);
- facing theta(t): the direction of q's displacement over one period centred on t;
- the cycle: the pose minus q(t), turned by -theta(t) (so it walks along +X, gait +z), heights kept
  (the vertical bob stays), sampled at ``PHASES`` phases over one period from the middle of the
  gait; the small mismatch between its end and start is spread linearly over the cycle so it loops;
- stride: the distance q travels over that period (metres per cycle).

Carrying (``Bodies``): each pedestrian gets a cycle (of its emotion where the library has labels,
else any; seeded) and a random start phase. Poses are produced at ``fps`` (the artifact's): the
2D path is interpolated linearly in time between control steps, the phase advances by distance
walked (``phase += distance / stride``), the cycle turns to face along the step's velocity and is
placed with its root on the path. A pedestrian slower than ``STILL`` m/s keeps its facing, and its
phase advances only by the little it moves (standing still: a frozen pose). A pedestrian whose
emotion changes (the world's reaction) switches to a cycle of the new emotion at the same phase.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ewarenet.contract import CANONICAL_JOINTS
from ewarenet.contract.gait_file import DataError, read_gait_arrays
from ewarenet.navigation.intent import gait_to_plane

PHASES = 64                       # samples per extracted cycle
STILL = 0.05                      # m/s: slower than this keeps the last facing
MIN_PERIOD_S, MAX_PERIOD_S = 0.4, 2.5    # human gait cycles are about 0.9-1.3 s
J = {name: i for i, name in enumerate(CANONICAL_JOINTS)}


# --- reading ---------------------------------------------------------------------------------------
def read_gait_file(path: str | Path, fps: float = 30.0) -> dict:
    """The arrays of a ``.npz`` gait file (read and checked as a whole by the contract's
    ``read_gait_arrays``), with what the bodies need on top: ``gaits`` (N >= 1, T >= 2, 16, 3)
    float32, ``length`` (N,) in [2, T], ``emotion`` (N,) in -1..3, ``mask`` (N, T, 16) and ``fps``
    (the file's, else ``fps``)."""
    path = Path(path)
    arrays = read_gait_arrays(path, "gait library")
    g = arrays["gaits"]
    if g.shape[3] != 3 or g.shape[0] < 1 or g.shape[1] < 2:
        raise DataError(path, "gaits", f"must be (N >= 1, T >= 2, 16, 3) (metres, y up), got {list(g.shape)}")
    n, t = g.shape[:2]
    out = {"gaits": g.astype(np.float32), "fps": float(fps) if arrays["fps"] is None else arrays["fps"]}
    out["mask"] = arrays["mask"] if arrays["mask"] is not None else np.ones((n, t, 16), bool)
    out["length"] = (arrays["length"] if arrays["length"] is not None else np.full(n, t)).astype(int)
    out["emotion"] = (arrays["emotion"] if arrays["emotion"] is not None else np.full(n, -1)).astype(int)
    if ((out["length"] < 2) | (out["length"] > t)).any():
        raise DataError(path, "length", f"must be in [2, T = {t}], got {out['length'].tolist()[:8]}")
    if ((out["emotion"] < -1) | (out["emotion"] > 3)).any():
        raise DataError(path, "emotion", "must be -1 (unknown) or 0..3 (happy, sad, angry, neutral)")
    return out


# --- cycles ----------------------------------------------------------------------------------------
def _ground(p: np.ndarray) -> np.ndarray:
    return gait_to_plane(p)


def _interp(a: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``a`` (T, ...) linearly interpolated at fractional frames ``at`` (M,)."""
    at = np.clip(at, 0, len(a) - 1)
    i = np.minimum(np.floor(at).astype(int), len(a) - 2)
    w = (at - i).reshape(-1, *[1] * (a.ndim - 1))
    return a[i] * (1 - w) + a[i + 1] * w


def _centred_mean(x: np.ndarray, width: int) -> np.ndarray:
    """Moving average of ``x`` (T, ...) over ``width`` frames centred on each (clipped at the ends)."""
    c = np.concatenate([np.zeros((1, *x.shape[1:])), np.cumsum(x, axis=0)])
    t = np.arange(len(x))
    lo, hi = np.clip(t - width // 2, 0, len(x)), np.clip(t - width // 2 + width, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo).reshape(-1, *[1] * (x.ndim - 1))


def gait_period(gait: np.ndarray, fps: float) -> float:
    """Frames per gait cycle (module docstring): autocorrelation of the feet's separation."""
    g = _ground(np.asarray(gait, dtype=float))
    d = g[-1, J["root"]] - g[0, J["root"]]
    if np.hypot(*d) < 1e-3:
        raise ValueError("the root does not travel: not a walking gait")
    s = (g[:, J["left_foot"]] - g[:, J["right_foot"]]) @ (d / np.hypot(*d))
    s = s - s.mean()
    T = len(s)
    lo, hi = max(2, int(MIN_PERIOD_S * fps)), min(int(np.ceil(MAX_PERIOD_S * fps)), T // 2)
    if hi <= lo:
        raise ValueError(f"{T} frames at {fps:g} fps hold less than two gait cycles of {MIN_PERIOD_S} s or more")
    lags = np.arange(lo - 1, hi + 2)
    r = np.array([np.dot(s[:-L], s[L:]) / max(np.sqrt(np.dot(s[:-L], s[:-L]) * np.dot(s[L:], s[L:])), 1e-12)
                  for L in lags])
    inner = r[1:-1]
    peaks = np.flatnonzero((inner >= r[:-2]) & (inner >= r[2:]) & (inner > 0.5))
    if not len(peaks):
        raise ValueError("no repeating step pattern (feet separation not periodic)")
    best = peaks[inner[peaks] >= 0.9 * inner[peaks].max()][0] + 1      # the first strong peak, not its multiples
    a, b, c = r[best - 1], r[best], r[best + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c) if a - 2 * b + c < 0 else 0.0
    return float(lags[best] + np.clip(shift, -0.5, 0.5))


def extract_cycle(gait: np.ndarray, fps: float) -> tuple[np.ndarray, float, float]:
    """One walking cycle of ``gait`` (T, 16, 3): ``(cycle (PHASES, 16, 3), stride m, period frames)``,
    the cycle walking along gait +z (plane +X) with its root's mean ground position at the origin."""
    g = np.asarray(gait, dtype=float)
    P = gait_period(g, fps)
    T = len(g)
    if T - 1 < P:
        raise ValueError(f"{T} frames hold less than one gait cycle of {P:.1f} frames")
    ground = _ground(g)                                              # (T, 16, 2)
    q = _centred_mean(ground[:, J["root"]], max(1, int(round(P))))   # travel
    half = P / 2
    t = np.arange(T)
    ahead = _interp(q, np.minimum(t + half, T - 1)) - _interp(q, np.maximum(t - half, 0))
    theta = np.arctan2(ahead[:, 1], ahead[:, 0])
    rel = ground - q[:, None]
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    X, Y = c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]
    local = np.stack([Y, g[..., 1], X], axis=-1)                    # (T, 16, 3) gait axes, walking along +z
    t0 = max(0.0, (T - 1 - P) / 2)                                   # the middle cycle: least edge effect
    at = t0 + P * np.arange(PHASES + 1) / PHASES
    cyc = _interp(local, at)
    cyc -= (np.arange(PHASES + 1) / PHASES)[:, None, None] * (cyc[-1] - cyc[0])   # close the loop
    cyc = cyc[:-1]
    cyc[..., [0, 2]] -= cyc[:, J["root"], [0, 2]].mean(0)
    stride = float(np.hypot(*(_interp(q, np.array([t0 + P]))[0] - _interp(q, np.array([t0]))[0])))
    if not stride > 1e-3:
        raise ValueError("the root travels no distance over a cycle")
    return cyc.astype(np.float32), stride, P


@dataclass
class GaitLibrary:
    """Walking cycles: ``cycles`` (K, PHASES, 16, 3) float32 (walking along +x, root's mean ground
    position at the origin), ``stride`` (K,) metres per cycle, ``emotion`` (K,) (-1 unknown)."""
    cycles: np.ndarray
    stride: np.ndarray
    emotion: np.ndarray
    source: str = ""

    @property
    def reach(self) -> float:
        """The farthest any joint gets from the root's path point along any axis, however the cycle is
        turned (metres): the larger of its horizontal distance and its height."""
        c = self.cycles
        return float(max(np.hypot(c[..., 0], c[..., 2]).max(), np.abs(c[..., 1]).max()))

    def pick(self, emotion: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """A cycle per pedestrian: one of its emotion where the library has some, else any."""
        emotion = np.asarray(emotion)
        u = rng.random(len(emotion))
        out = np.floor(u * len(self.stride)).astype(int)
        for e in np.unique(emotion):
            pool = np.flatnonzero(self.emotion == e)
            if len(pool):
                rows = emotion == e
                out[rows] = pool[np.floor(u[rows] * len(pool)).astype(int)]
        return out


def load_library(path: str | Path, fps: float = 30.0) -> GaitLibrary:
    """Every gait of a ``.npz`` file as a walking cycle (``fps``: for a file without one). A gait that
    yields no cycle fails naming the file and the gait, as does a gait with unobserved joints."""
    a = read_gait_file(path, fps)
    cycles, strides = [], []
    for i, (g, L, m) in enumerate(zip(a["gaits"], a["length"], a["mask"])):
        if not m[:L].all() or not np.isfinite(g[:L]).all():
            raise ValueError(f"{path}: gaits[{i}] has unobserved or non-finite joints in its {L} frames; "
                             "a library gait must be fully observed")
        try:
            cyc, stride, _ = extract_cycle(g[:L], a["fps"])
        except ValueError as ex:
            raise ValueError(f"{path}: gaits[{i}]: {ex}") from None
        cycles.append(cyc)
        strides.append(stride)
    return GaitLibrary(np.stack(cycles), np.array(strides), a["emotion"].copy(), str(path))


# --- carrying --------------------------------------------------------------------------------------
class Bodies:
    """Poses of n pedestrians at ``fps`` along their paths; ``frames`` (n, window, 16, 3) float32
    holds the last ``window`` poses in the world frame (gait axes as a camera looking along +X sees
    them, ``intent.py``: x = Y, y up, z = X), oldest first."""

    def __init__(self, library: GaitLibrary, fps: float, window: int):
        self.library, self.fps, self.window = library, float(fps), int(window)

    def reset(self, pos, vel, emotion, rng: np.random.Generator) -> None:
        """Pedestrians at ``pos`` (n, 2) walking at ``vel`` (n, 2); the window is filled as if they had
        walked at that velocity so far (as the world's position history). A non-finite position (a
        replayed crowd's empty slot) stands still at the origin until ``restart`` fills it."""
        pos, vel = _finite(pos), _finite(vel)
        n = len(pos)
        self.emotion, self.rng = np.array(emotion, copy=True), rng
        self.cycle = self.library.pick(self.emotion, rng)
        self.phase, self.facing = np.zeros(n), np.zeros(n)
        # a ring of window slots stored twice over (slot k at k and k + window): the last window
        # frames are always one contiguous slice, and a step writes only its new frames
        self._ring = np.zeros((n, 2 * self.window, 16, 3), np.float32)
        self._head, self.time, self.next_frame, self.xy = 0, 0.0, 1, pos.copy()
        self.restart(np.arange(n), pos, vel)

    def restart(self, rows, pos, vel) -> None:
        """Pedestrians ``rows`` start afresh at ``pos`` (len(rows), 2) walking at ``vel``: a new phase
        and facing, and their window refilled as if they had walked at ``vel`` so far (a replayed
        slot's new occupant)."""
        rows = np.asarray(rows, dtype=int)
        if not len(rows):
            return
        pos, vel = _finite(pos), _finite(vel)
        self.phase[rows] = self.rng.random(len(rows))
        speed = np.hypot(vel[:, 0], vel[:, 1])
        self.facing[rows] = np.where(speed > STILL, np.arctan2(vel[:, 1], vel[:, 0]),
                                     self.rng.uniform(-np.pi, np.pi, len(rows)))
        back = (np.arange(self.window) - (self.window - 1)) / self.fps          # (window,) seconds, <= 0
        xy = pos[:, None] + back[None, :, None] * vel[:, None]
        phase = self.phase[rows, None] + back[None] * speed[:, None] / self.stride[rows, None]
        cycle, self.cycle = self.cycle, self.cycle[rows]                        # _pose reads self.cycle
        try:
            first = self._pose(phase, np.repeat(self.facing[rows, None], self.window, 1), xy)
        finally:
            self.cycle = cycle
        slots = (self._head + np.arange(self.window)) % self.window            # oldest first
        self._ring[rows[:, None], slots[None]] = first
        self._ring[rows[:, None], slots[None] + self.window] = first
        self.xy[rows] = pos

    @property
    def frames(self) -> np.ndarray:
        """The last ``window`` poses (n, window, 16, 3), oldest first (a view: copy to keep)."""
        return self._ring[:, self._head:self._head + self.window]

    @property
    def stride(self) -> np.ndarray:
        return self.library.stride[self.cycle]

    def step(self, pos, dt: float, emotion=None) -> None:
        """The pedestrians moved from their last positions to ``pos`` (n, 2) over ``dt`` seconds (a
        non-finite position, a replayed crowd's empty slot, stays where it was)."""
        pos = np.asarray(pos, float).reshape(-1, 2)
        pos = np.where(np.isfinite(pos), pos, self.xy)
        if emotion is not None and (emotion != self.emotion).any():
            changed = emotion != self.emotion
            self.emotion = np.array(emotion, copy=True)
            self.cycle[changed] = self.library.pick(self.emotion[changed], self.rng)
        start, end = self.time, self.time + dt
        stamps = np.arange(self.next_frame, int(np.floor(end * self.fps + 1e-9)) + 1) / self.fps
        move = pos - self.xy
        dist = np.hypot(move[:, 0], move[:, 1])
        turn = dist > STILL * dt
        self.facing[turn] = np.arctan2(move[turn, 1], move[turn, 0])
        if len(stamps):
            w = (stamps - start) / dt                                              # (F,) in (0, 1]
            xy = self.xy[:, None] + w[None, :, None] * move[:, None]
            phase = self.phase[:, None] + w[None] * (dist / self.stride)[:, None]
            new = self._pose(phase, np.repeat(self.facing[:, None], len(stamps), 1), xy)
            F = min(len(stamps), self.window)
            slots = (self._head + np.arange(F)) % self.window                    # the oldest F make room
            self._ring[:, slots] = self._ring[:, slots + self.window] = new[:, -F:]
            self._head = (self._head + F) % self.window
            self.next_frame += len(stamps)
        self.phase = (self.phase + dist / self.stride) % 1.0
        self.time, self.xy = end, pos.copy()

    def _pose(self, phase: np.ndarray, facing: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Poses (n, F, 16, 3) at ``phase`` (n, F) cycles, facing ``facing`` (n, F) rad, rooted at ``xy`` (n, F, 2)."""
        u = (phase % 1.0) * PHASES
        i0 = np.floor(u).astype(int) % PHASES
        w = (u - np.floor(u)).astype(np.float32)[..., None, None]
        k = self.cycle[:, None]
        a, b = self.library.cycles[k, i0], self.library.cycles[k, (i0 + 1) % PHASES]
        local = a + w * (b - a)
        c, s = np.cos(facing)[..., None].astype(np.float32), np.sin(facing)[..., None].astype(np.float32)
        # the cycle's ground (lz, lx) turned by facing to (X, Y), then gait axes x = Y, z = X
        out = np.empty_like(local)
        out[..., 0] = s * local[..., 2] + c * local[..., 0] + xy[..., 1, None]
        out[..., 1] = local[..., 1]
        out[..., 2] = c * local[..., 2] - s * local[..., 0] + xy[..., 0, None]
        return out


def _finite(xy) -> np.ndarray:
    """(n, 2) floats with non-finite rows (empty replay slots) set to zero."""
    a = np.asarray(xy, float).reshape(-1, 2)
    return np.where(np.isfinite(a).all(axis=1, keepdims=True), a, 0.0)


def to_robot_frame(frames: np.ndarray, origin, heading: float) -> np.ndarray:
    """World-frame gaits (..., 16, 3) -> the robot's frame (X ahead, Y left on the plane) in the
    camera's gait axes (``intent.py``): x = left, y up, z = ahead."""
    c, s = np.float32(np.cos(heading)), np.float32(np.sin(heading))
    dx = frames[..., 2] - np.float32(origin[0])
    dy = frames[..., 0] - np.float32(origin[1])
    out = np.empty(frames.shape, np.float32)
    out[..., 0] = c * dy - s * dx
    out[..., 1] = frames[..., 1]
    out[..., 2] = c * dx + s * dy
    return out
