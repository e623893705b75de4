"""What differs between capture systems and people, randomised over the synthetic walkers (numpy only).

The procedural walkers (``synthetic.generate_gaits``) are exact forward kinematics of one body
model, seen at exactly 30 fps, with the joints where that model puts them. Real gait data differ
in every one of those respects, and an emotion model trained on the walkers alone may learn them.
``generate_gaits(capture=...)`` passes each gait through a simulated capture of its own, drawn here:

- body: height ~ N(``height``) and each segment length x (1 + N(0, ``proportions``)) per walker;
- the capture system (one per gait, shares ``systems``), which decides the skeleton the joints are
  put on, where the joints sit and how noisy they are (``SYSTEMS``, below);
- the frame rate: the system samples the motion at its own rate (a random clock phase), and the
  samples are resampled linearly to the output rate; the true rate is also off the labelled one by
  up to +-``fps_error`` (loaders assume 30 fps; a gait captured at another rate and labelled 30
  looks faster or slower);
- tracking noise (white, per joint and capture frame; hands and feet x 1.5, the head x 1.2) and
  dropped joints (runs of 2-10 capture frames, never the root), filled by linear interpolation in
  time like a tracker's "inferred" joints and marked False in the record's mask (as the NTU reader
  marks untracked joints), so the gaits stay complete;
- walking direction (a heading offset within +-``heading`` deg), a turn (a constant yaw rate
  within +-``turn_rate`` deg/s about the gait's middle) and speed changes within the walk (the
  gait time runs at 1 + a sin(2 pi t / P + phase), a <= ``speed_change``, P in ``speed_period``
  s: cadence and speed change together, the stride stays);
- root-centred output, like EWalk (joint 0 is exactly 0 in every frame).

Capture systems (``SYSTEMS``; every value is chosen, not fitted, except EWalk's bone lengths):

========  ============  ===========  ==========  =========  ==========  =========  ============
system    skeleton      scale        noise (m)   dropout    fps         head tilt  body pitch
========  ============  ===========  ==========  =========  ==========  =========  ============
kinect    the walker's  1            0.008-0.02  0.2-1 %    30          0-10 deg   -6..6 deg
mocap     fixed (1/set) 0.70-1.10    0.0005-.003 0          60/100/120  0-15 deg   -3..3 deg
ewalk     EWalk's own   0.95-1.05    0-0.002     0          25/30       30-50 deg  2..14 deg
========  ============  ===========  ==========  =========  ==========  =========  ============

- skeleton: the joints are re-posed by forward kinematics along the walker's bone directions with
  other bone lengths: "the walker's" keeps them (a depth camera measures the person); "fixed"
  retargets every gait of one of ``datasets`` virtual motion-capture sets to that set's one
  skeleton (the batch's mean bones x (1 + N(0, 0.06)) per bone pair), as optical mocap retargeted
  to a character is; "EWalk's own" retargets to the bone lengths measured on the EWalk sample
  gaits (``EWALK_BONES``; identical across EWalk's subjects, at about 0.75 of metre scale). Scale
  multiplies the whole skeleton (a set whose units are not metres).
- joint placement: each joint of a kinect gait is moved by a constant offset N(0, 0.02) m (a
  depth camera's joints are not the anatomical centres, and its bone lengths vary; the retargeted
  systems keep theirs exact, as EWalk's vary by < 0.4 %), the head bone is tilted forward by the head tilt
  (EWalk's head joint sits 43-58 deg forward of its neck, near the face; the walkers' at ~15),
  and the shoulder joints drop and move forward (kinect 0-6 deg each, mocap 0-6, ewalk 12-28 /
  5-15; EWalk's shoulders sit 18-28 deg below its neck). Angles are gait means measured on the
  EWalk samples with ``gait_stats`` (``scripts/walker_stats.py``).
- body pitch: the whole skeleton leans about the root (a tilted camera or retarget; EWalk's
  neck is 9-12 deg in front of its root and its feet mostly behind it).
- noise, dropout and fps: the noise sd (x scale) and the rate at which a joint's dropout run
  starts, per capture frame, are drawn per gait in the ranges above.

Everything is drawn from its own stream, ``numpy.random.default_rng([seed, 2])``: the walkers'
emotions, subjects and styles are those of ``capture=None`` with the same seed (their bodies are
re-drawn, wider), and the same seed gives the same captures. Root-centred cycles only
(``mode="cycle"``, the emotion data); walk mode refuses a capture.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from .skeleton import NUM_JOINTS, PARENTS, rotation_y

# Bone lengths (joint 1..15, the bone ending at each joint) of the EWalk sample gaits in
# ../shared/data/ewalk (mean of the three; they differ between gaits by < 0.003).
EWALK_BONES = (0.192, 0.203, 0.142, 0.121, 0.223, 0.197, 0.121, 0.223, 0.197,
               0.111, 0.358, 0.348, 0.111, 0.358, 0.348)

# name: skeleton, scale range, noise sd range (m), dropout start rate range (per joint and capture
# frame), capture fps choices, placement sd (m), head tilt range, shoulder drop range, shoulder
# forward range, body pitch range (deg). Chosen values (module docstring).
SYSTEMS: dict[str, dict] = {
    "kinect": dict(skeleton="own", scale=(1.0, 1.0), noise=(0.008, 0.02), dropout=(0.002, 0.01),
                   fps=(30.0,), placement=0.02, head_tilt=(0.0, 10.0), shoulder_drop=(0.0, 6.0),
                   shoulder_forward=(0.0, 6.0), pitch=(-6.0, 6.0)),
    "mocap": dict(skeleton="fixed", scale=(0.70, 1.10), noise=(0.0005, 0.003), dropout=(0.0, 0.0),
                  fps=(60.0, 100.0, 120.0), placement=0.0, head_tilt=(0.0, 15.0), shoulder_drop=(0.0, 6.0),
                  shoulder_forward=(0.0, 6.0), pitch=(-3.0, 3.0)),
    "ewalk": dict(skeleton="ewalk", scale=(0.95, 1.05), noise=(0.0, 0.002), dropout=(0.0, 0.0),
                  fps=(25.0, 30.0), placement=0.0, head_tilt=(30.0, 50.0), shoulder_drop=(12.0, 28.0),
                  shoulder_forward=(5.0, 15.0), pitch=(2.0, 14.0)),
}
SKELETONS = ("own", "fixed", "ewalk")

# capture="varied": every knob on. A dict given as ``capture`` overrides these keys.
VARIED: dict = dict(systems={"kinect": 1.0, "mocap": 1.0, "ewalk": 1.0}, height=(1.70, 0.10),
                    proportions=0.05, fps_error=0.10, heading=8.0, turn_rate=6.0, speed_change=0.15,
                    speed_period=(2.0, 6.0), noise=1.0, dropout=1.0, datasets=6)

_JOINT_NOISE = np.ones(NUM_JOINTS)
_JOINT_NOISE[[6, 9, 12, 15]] = 1.5   # hands and feet: fast, often occluded
_JOINT_NOISE[3] = 1.2
_PAIRS = ((4, 7), (5, 8), (6, 9), (10, 13), (11, 14), (12, 15))   # left/right bones share a length
# _CHAIN[j, k] = 1 where the bone ending at joint k lies on the path from the root to joint j
_CHAIN = np.zeros((NUM_JOINTS, NUM_JOINTS))
for _j in range(1, NUM_JOINTS):
    _k = _j
    while _k > 0:
        _CHAIN[_j, _k], _k = 1.0, PARENTS[_k]
_RUN = (2, 10)                       # dropout run length in capture frames (inclusive)


def resolve(capture) -> dict | None:
    """The knobs for ``generate_gaits(capture=...)``: None / "none" = off, "varied" = ``VARIED``,
    a mapping = ``VARIED`` with those keys replaced. Raises ValueError naming a bad key."""
    if capture is None or (isinstance(capture, str) and capture == "none"):
        return None
    if isinstance(capture, str):
        if capture != "varied":
            raise ValueError(f"capture must be None, 'none', 'varied' or a mapping of knobs, got {capture!r}")
        capture = {}
    if not isinstance(capture, Mapping):
        raise ValueError(f"capture must be None, 'none', 'varied' or a mapping of knobs, got {capture!r}")
    unknown = [key for key in capture if key not in VARIED]
    if unknown:
        raise ValueError(f"capture: unknown knob {unknown[0]!r}; knobs: {sorted(VARIED)}")
    return _checked({**VARIED, **capture})


def _number(knobs: dict, key: str, lo: float = 0.0, hi: float = np.inf) -> float:
    v = knobs[key]
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not np.isfinite(v) or not lo <= v <= hi:
        raise ValueError(f"capture: {key} must be a number in [{lo}, {hi}], got {v!r}")
    return float(v)


def _pair(knobs: dict, key: str, ordered: bool) -> tuple[float, float]:
    v = knobs[key]
    if isinstance(v, (str, bytes)) or not isinstance(v, Sequence) or len(v) != 2:
        raise ValueError(f"capture: {key} must be a pair of numbers, got {v!r}")
    a, b = (_number({key: x}, key) for x in v)
    if ordered and a > b:
        raise ValueError(f"capture: {key} must be (low, high), got {v!r}")
    return a, b


def _checked(knobs: dict) -> dict:
    systems = knobs["systems"]
    if not isinstance(systems, Mapping) or not systems:
        raise ValueError(f"capture: systems must map system names {sorted(SYSTEMS)} to shares, got {systems!r}")
    shares = {}
    for name, w in systems.items():
        if name not in SYSTEMS:
            raise ValueError(f"capture: systems: unknown system {name!r}; systems: {sorted(SYSTEMS)}")
        shares[str(name)] = _number({f"systems.{name}": w}, f"systems.{name}")
    if sum(shares.values()) <= 0:
        raise ValueError(f"capture: systems shares must not all be 0, got {dict(systems)!r}")
    out = {"systems": shares, "height": _pair(knobs, "height", ordered=False),
           "speed_period": _pair(knobs, "speed_period", ordered=True)}
    if out["height"][0] <= 0 or out["speed_period"][0] <= 0:
        raise ValueError("capture: height's mean and speed_period's low end must be > 0")
    for key, hi in (("proportions", 0.3), ("fps_error", 0.5), ("heading", 180.0), ("turn_rate", 90.0),
                    ("speed_change", 0.5), ("noise", np.inf), ("dropout", np.inf)):
        out[key] = _number(knobs, key, 0.0, hi)
    d = knobs["datasets"]
    if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 1:
        raise ValueError(f"capture: datasets must be a positive integer, got {d!r}")
    out["datasets"] = int(d)
    return out


def draw_bodies(rng: np.random.Generator, n_subjects: int, knobs: dict, segments: Mapping[str, float]):
    """Per-subject height and relative segment deviations, wider than the plain walkers'."""
    mean, sd = knobs["height"]
    height = np.clip(rng.normal(mean, sd, n_subjects), mean - 3 * sd, mean + 3 * sd)
    p = knobs["proportions"]
    prop = np.clip(rng.normal(0.0, p, (n_subjects, len(segments))), -3 * p, 3 * p)
    return height, prop


def draw(rng: np.random.Generator, n: int, knobs: dict) -> dict[str, np.ndarray]:
    """Per-gait capture parameters for ``n`` gaits (the knobs of ``resolve``)."""
    names = list(knobs["systems"])
    share = np.array([knobs["systems"][k] for k in names])
    system = rng.choice(len(names), n, p=share / share.sum())
    u = rng.uniform(0.0, 1.0, (8, n))

    def per_system(field, i):
        lo = np.array([SYSTEMS[names[s]][field][0] for s in system])
        hi = np.array([SYSTEMS[names[s]][field][-1] for s in system])
        return lo + u[i] * (hi - lo)

    fps = np.array([rng.choice(SYSTEMS[names[s]]["fps"]) for s in system])
    p = {
        "system": np.array(names, dtype=object)[system], "scale": per_system("scale", 0),
        "noise": per_system("noise", 1) * knobs["noise"], "dropout": per_system("dropout", 2) * knobs["dropout"],
        "head_tilt": per_system("head_tilt", 3), "shoulder_drop": per_system("shoulder_drop", 4),
        "shoulder_forward": per_system("shoulder_forward", 5), "pitch": per_system("pitch", 6),
        "placement": np.array([SYSTEMS[names[s]]["placement"] for s in system]),
        "fps_capture": fps, "clock_phase": u[7] / fps,
        "fps_error": rng.uniform(-1.0, 1.0, n) * knobs["fps_error"],
        "heading": rng.uniform(-1.0, 1.0, n) * knobs["heading"],
        "turn_rate": rng.uniform(-1.0, 1.0, n) * knobs["turn_rate"],
        "speed_change": rng.uniform(0.0, 1.0, n) * knobs["speed_change"],
        "speed_period": rng.uniform(*knobs["speed_period"], n),
        "speed_phase": rng.uniform(0.0, 2.0 * np.pi, n),
        "dataset": rng.integers(0, knobs["datasets"], n),
        "offsets": rng.standard_normal((n, NUM_JOINTS, 3)),
        "seed": rng.integers(0, 2**63 - 1, n),      # each gait's noise and dropouts, drawn per chunk
    }
    # one fixed skeleton per virtual mocap set: relative deviation per bone (left/right alike)
    dev = rng.normal(0.0, 0.06, (knobs["datasets"], NUM_JOINTS))
    for a, b in _PAIRS:
        dev[:, b] = dev[:, a]
    p["dataset_bones"] = dev
    return p


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def _tilt_forward(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate ``(..., 3)`` about +x by ``angle`` rad: up (0, 1, 0) goes to (0, cos, -sin), forward."""
    c, s = np.cos(angle)[..., None], np.sin(angle)[..., None]
    y, z = v[..., 1:2], v[..., 2:3]
    return np.concatenate([v[..., :1], c * y + s * z, -s * y + c * z], -1)


def _bone_lengths(pos: np.ndarray, p: dict, sl: np.ndarray) -> np.ndarray:
    """Target bone lengths (n, 16) per gait (index 0 unused) for its system's skeleton."""
    own = np.linalg.norm(pos[:, 0, 1:] - pos[:, 0, PARENTS[1:]], axis=-1)          # frame 0: constant
    lengths = np.concatenate([np.zeros((len(own), 1)), own], 1)
    fixed = p["mean_bones"][None, :] * (1.0 + p["dataset_bones"][p["dataset"][sl]])
    ewalk = np.concatenate([[0.0], EWALK_BONES])[None, :]
    kind = p["system"][sl]
    skeleton = np.array([SYSTEMS[k]["skeleton"] for k in kind])
    lengths = np.where((skeleton == "fixed")[:, None], fixed, lengths)
    lengths = np.where((skeleton == "ewalk")[:, None], ewalk, lengths)
    return lengths * p["scale"][sl][:, None]


def _retarget(pos: np.ndarray, p: dict, sl: np.ndarray) -> np.ndarray:
    """Re-pose ``pos`` (n, T, 16, 3), root-centred, on each gait's skeleton and joint placement."""
    rad = np.deg2rad
    dirs = _unit(pos[:, :, 1:] - pos[:, :, PARENTS[1:]])                        # (n, T, 15, 3)
    dirs = np.concatenate([np.zeros_like(dirs[:, :, :1]), dirs], 2)
    col = lambda a: a[sl][:, None]  # noqa: E731
    dirs[:, :, 3] = _tilt_forward(dirs[:, :, 3], col(rad(p["head_tilt"])))
    for j in (4, 7):   # neck -> shoulder: drop and bring forward, by their tangents
        lateral = np.abs(dirs[:, :, j, :1])
        shift = np.stack([np.zeros_like(lateral[..., 0]), -np.tan(col(rad(p["shoulder_drop"]))) * lateral[..., 0],
                          -np.tan(col(rad(p["shoulder_forward"]))) * lateral[..., 0]], -1)
        dirs[:, :, j] = _unit(dirs[:, :, j] + shift)
    bones = _bone_lengths(pos, p, sl)[:, None, :, None] * dirs
    out = _CHAIN @ bones                # forward kinematics from the root at 0
    out += (p["offsets"][sl] * (p["placement"][sl] * p["scale"][sl])[:, None, None])[:, None]
    out -= out[:, :, :1]
    return _tilt_forward(out, rad(p["pitch"][sl])[:, None, None])


def _sample(x: np.ndarray, at: np.ndarray) -> np.ndarray:
    """Linear interpolation of ``x`` (n, T, ...) at fractional frame indices ``at`` (n, K), clamped."""
    at = np.clip(at, 0.0, x.shape[1] - 1.0)
    i0 = np.minimum(np.floor(at).astype(np.int64), x.shape[1] - 2)
    f = (at - i0)[..., None, None]
    take = lambda i: np.take_along_axis(x, i[:, :, None, None], 1)  # noqa: E731
    return take(i0) * (1.0 - f) + take(i0 + 1) * f


def _dropouts(rng: np.random.Generator, rate: float, shape: tuple[int, int]) -> np.ndarray:
    """(frames, joints) True where dropped: runs of ``_RUN`` frames starting at ``rate``; root kept."""
    start = rng.random(shape) < rate
    length = rng.integers(_RUN[0], _RUN[1] + 1, shape)
    drop = np.zeros(shape, bool)
    for k in range(_RUN[1]):
        drop[k:] |= (start & (length > k))[:shape[0] - k]
    drop[:, 0] = False
    return drop


def _fill(x: np.ndarray, drop: np.ndarray, t: np.ndarray) -> None:
    """Fill dropped samples of ``x`` (frames, joints, 3) in place, linearly in time ``t``."""
    for j in np.flatnonzero(drop.any(0)):
        ok = ~drop[:, j]
        if ok.any():
            for c in range(3):
                x[drop[:, j], j, c] = np.interp(t[drop[:, j]], t[ok], x[ok, j, c])


def apply(pose, frames: int, fps: float, p: dict, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Capture gaits ``idx`` (indices into the parameters ``p`` of ``draw``): ``pose(rows, times)``
    poses gaits ``idx[rows]`` at gait times ``times`` (len(rows), C) s. Returns (gaits (n, frames,
    16, 3) float32, mask (n, frames, 16) True where tracked)."""
    idx = np.asarray(idx)
    gaits = np.empty((len(idx), frames, NUM_JOINTS, 3))
    mask = np.empty((len(idx), frames, NUM_JOINTS), bool)
    fps_c = p["fps_capture"][idx]
    for rate in np.unique(fps_c):        # one capture clock per group: no padding to the fastest
        rows = np.flatnonzero(fps_c == rate)
        gaits[rows], mask[rows] = _capture_group(pose, rows, idx[rows], frames, fps, float(rate), p)
    t = np.arange(frames)[None, :] / fps
    col = lambda a: a[idx][:, None]  # noqa: E731
    # walking direction and a turn about the gait's middle; root-centred like EWalk
    yaw = rotation_y(col(p["heading"]) + col(p["turn_rate"]) * (t - 0.5 * t[:, -1:]))   # (n, T, 3, 3)
    gaits = np.squeeze(yaw[:, :, None] @ (gaits - gaits[:, :, :1])[..., None], -1)
    return gaits.astype(np.float32), mask


def _capture_group(pose, rows: np.ndarray, idx: np.ndarray, frames: int, fps: float, rate: float,
                   p: dict) -> tuple[np.ndarray, np.ndarray]:
    """Gaits ``idx`` captured at ``rate`` fps and resampled to the output's ``frames`` at ``fps``."""
    col = lambda a: a[idx][:, None]  # noqa: E731
    # capture frames: the system's clock (a random phase, from just before 0); the walker's pace
    # changes, so gait time g runs at 1 + a sin(omega t + phase) of real time
    duration = (frames - 1) / fps * (1.0 + np.max(np.abs(p["fps_error"][idx])))
    n_cap = int(np.ceil(duration * rate)) + 3
    start = col(p["clock_phase"]) - 1.0 / rate
    tau = start + np.arange(n_cap)[None, :] / rate
    omega = 2.0 * np.pi / col(p["speed_period"])
    phase = col(p["speed_phase"])
    gait_time = tau + col(p["speed_change"]) / omega * (np.cos(phase) - np.cos(omega * tau + phase))
    x = _retarget(np.asarray(pose(rows, gait_time), np.float64), p, idx)       # (n, C, 16, 3)
    drop = np.zeros(x.shape[:3], bool)
    for i, g in enumerate(idx):
        r = np.random.default_rng(int(p["seed"][g]))
        x[i] += p["noise"][g] * p["scale"][g] * _JOINT_NOISE[None, :, None] * r.standard_normal(x.shape[1:])
        if p["dropout"][g] > 0:
            drop[i] = _dropouts(r, p["dropout"][g], drop.shape[1:])
            _fill(x[i], drop[i], tau[i])
    # output frames: labelled fps, the true rate off by fps_error; linear resampling of the capture
    at = (np.arange(frames)[None, :] / fps * (1.0 + col(p["fps_error"])) - start) * rate
    out = _sample(x, at)
    i0 = np.minimum(np.floor(at).astype(np.int64), n_cap - 2)
    seen = ~drop
    mask = np.take_along_axis(seen, i0[:, :, None], 1) & (
        ((at - i0) == 0.0)[:, :, None] | np.take_along_axis(seen, i0[:, :, None] + 1, 1))
    return out, mask


def summary(p: dict, i: int) -> dict:
    """One gait's capture parameters, as plain Python values (a record's ``meta["capture"]``)."""
    keys = ("scale", "noise", "dropout", "head_tilt", "shoulder_drop", "shoulder_forward", "pitch",
            "fps_capture", "fps_error", "heading", "turn_rate", "speed_change", "speed_period")
    out = {k: float(p[k][i]) for k in keys}
    out["system"] = str(p["system"][i])
    out["dataset"] = int(p["dataset"][i])
    return out


STAT_NAMES = ("frames", "height", "leg", "spread", "spread_rel", "root_speed", "arm_swing", "arm_swing_rel",
              "step_range_rel", "bone_cv", "trunk_angle", "head_angle", "shoulder_drop")


def gait_stats(gait: np.ndarray, fps: float = 30.0) -> dict[str, float]:
    """Simple statistics of one gait ``(T, 16, 3)`` (y up, facing -z), for comparing sources:

    frames; height: the largest head-above-lower-ankle distance (units of the data); leg: mean
    thigh + shin length; spread: mean over joints of the per-joint sd over time about the root;
    root_speed: mean root speed (units/s); arm_swing: wrist range along z about the root, mean of
    both; *_rel: divided by leg; step_range_rel: ankle range along z / leg; bone_cv: the mean over
    bones of sd / mean of the bone's length over time; trunk_angle, head_angle: mean angle from the
    vertical of root -> neck and neck -> head (deg, + = forward); shoulder_drop: mean angle of
    neck -> shoulder below the horizontal (deg)."""
    g = np.asarray(gait, np.float64)
    rel = g - g[:, :1]
    bones = np.linalg.norm(g[:, 1:] - g[:, PARENTS[1:]], axis=-1)
    leg = float(np.mean(bones[:, [10, 11, 13, 14]].reshape(len(g), 2, 2).sum(-1)))

    def forward_angle(a, b):
        v = g[:, b] - g[:, a]
        return float(np.degrees(np.mean(np.arctan2(-v[:, 2], v[:, 1]))))

    sh = np.concatenate([g[:, 4] - g[:, 2], g[:, 7] - g[:, 2]])
    arm = 0.5 * (np.ptp(rel[:, 6, 2]) + np.ptp(rel[:, 9, 2]))
    step = 0.5 * (np.ptp(rel[:, 12, 2]) + np.ptp(rel[:, 15, 2]))
    spread = float(np.mean(rel.std(0).mean(-1)))
    out = {"frames": float(len(g)), "height": float(np.max(g[:, 3, 1] - np.minimum(g[:, 12, 1], g[:, 15, 1]))),
           "leg": leg, "spread": spread, "spread_rel": spread / leg,
           "root_speed": float(np.mean(np.linalg.norm(np.diff(g[:, 0], axis=0), axis=-1)) * fps) if len(g) > 1 else 0.0,
           "arm_swing": float(arm), "arm_swing_rel": float(arm) / leg, "step_range_rel": float(step) / leg,
           "bone_cv": float(np.mean(bones.std(0) / np.maximum(bones.mean(0), 1e-9))),
           "trunk_angle": forward_angle(0, 2), "head_angle": forward_angle(2, 3),
           "shoulder_drop": float(np.degrees(np.mean(np.arctan2(-sh[:, 1], np.hypot(sh[:, 0], sh[:, 2])))))}
    return out
