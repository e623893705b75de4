"""Procedural emotional walkers: the project's built-in default dataset (numpy only).

Every gait is a walking human on the canonical 16-joint skeleton (``skeleton.JOINTS``), built by
forward kinematics from per-walker bone lengths, so bone lengths are exactly constant in time.
Units are metres, y up; heading 0 faces -z with the left side at -x (``skeleton`` conventions).

Style follows the gait-affect literature: Montepare, Goldstein & Clausen 1987 (angry gaits are
heavy-footed, sad gaits have little arm swing, happy/angry gaits are longer-strided and faster);
Roether, Omlor, Christensen & Giese 2009 (speed up for happy/angry, down for sad; head and trunk
flexion for sad; larger elbow flexion for angry); Gross, Crane & Fredrickson 2012 (sad: slower,
lower cadence, reduced arm swing, flexed head and trunk; angry and happy: faster, larger arm
swing; happy: upright posture). Numbers are plausible choices within those findings, not fits.

Per-emotion mean style (paper order 0 Happy, 1 Sad, 2 Angry, 3 Neutral), with the per-subject
(sd_s) and per-gait (sd_g) standard deviations, both multiplied by ``style_noise``:

==============  =======  =====  =====  =====  =======  =====  =====  ============================
parameter       unit     happy  sad    angry  neutral  sd_s   sd_g   meaning
==============  =======  =====  =====  =====  =======  =====  =====  ============================
speed           m/s      1.40   0.90   1.50   1.25     0.16   0.13   walking speed
cadence         steps/s  1.95   1.60   2.10   1.85     0.12   0.09   step frequency
arm_swing       deg      26     10     24     18       7      6      shoulder flexion amplitude
elbow_flex      deg      18     12     32     16       9      8      mean elbow flexion
arm_abduction   deg      7      3      12     6        4.5    4      arms held away from the body
trunk_lean      deg      1      11     6      3        4.5    4      forward trunk flexion
head_pitch      deg      -6     15     2      0        8      6.5    head flexion (+ = down)
bounce          m        0.025  0.006  0.020  0.012    0.009  0.008  extra vertical bounce
knee_flex       deg      62     50     58     57       6      5      peak swing knee flexion
stance_knee     deg      15     9      20     13       5      4.5    loading-response knee flexion
shoulder_hunch  deg      0      14     7      3        6      5      shoulder protraction
==============  =======  =====  =====  =====  =======  =====  =====  ============================

Each gait's style = emotion mean + subject offset + gait noise, clipped to a physical range, so
emotions overlap. At ``style_noise=1`` a linear discriminant on the true style vectors, about the
best any classifier can do, scores 80.0 % on the emotion network's own test walkers (the shipped
data and subject split, seed 0: ``python scripts/separability_ceiling.py``);
``tests/test_synthetic.py`` keeps such a figure inside 60-95 %.
Cadence also carries 60 % of a gait's speed deviation (people quicken as well as lengthen their
steps to walk faster); stride length follows from speed / cadence, and the hip swing amplitude
from the stride length and the walker's leg length. Bodies: height ~ N(1.70, 0.09) m, segment
lengths as fractions of height after Winter's anthropometric table, 3 % per-subject noise each.

Grounded style (``style="grounded"``, ``GROUNDED_TABLE``; the default stays the table above).
The same parameters, with the one set of numbers a search of the literature here turned up and
every direction taken from a study; magnitudes without a figure are chosen and say so:

==============  =====  =====  =====  =======  ======  ====================================================
parameter       happy  sad    angry  neutral  sd tot  source
==============  =====  =====  =====  =======  ======  ====================================================
speed (m/s)     1.45   1.00   1.45   1.26     0.28    neutral 1.26 +- 0.07 (SE, n = 16: sd 0.28) m/s in a
                                                      laboratory walking condition (Front. Hum. Neurosci.
                                                      table, PMC4255593, T1). Joy and anger fastest,
                                                      sadness slowest (Gross et al. 2012; Halovic & Kroos
                                                      2018; Kang & Gross 2016; Alvarez et al. 2025, Sensors
                                                      25:6222); sad slower than neutral (Homagain & Ehgoetz
                                                      Martens 2023, PLoS One 18:e0284308). +-15 / -20 %: chosen
cadence (/s)    2.00   1.80   2.10   1.95     0.27    neutral 117 +- 4 (SE, n = 16: sd 16) steps/min, same
                                                      table. Angry a faster cadence than happy (Halovic &
                                                      Kroos); sad reduced cadence (Alvarez et al.), step
                                                      time longer than neutral but not significantly
                                                      (Homagain & Ehgoetz Martens). Magnitudes chosen
stride (m)      1.45   1.11   1.38   1.29     0.19    derived (2 speed / cadence); neutral reported 1.33 +-
                                                      0.05 (SE: sd 0.20) m, same table. Happy and angry
                                                      long, sad short strides (Halovic & Kroos; Alvarez)
arm_swing (deg) 26     10     26     18       10      happy and angry more arm movement, sad less (Halovic
                                                      & Kroos; Michalak et al. 2009; Gross et al.: larger
                                                      shoulder amplitude for anger and joy). Chosen values
elbow_flex      20     12     32     16       13      angry larger elbow flexion (Roether et al. 2009, as
                                                      this module cited before); chosen values
trunk_lean      -2     10     5      3        6.4     joy trunk extension, sadness thoracic flexion (Gross
                                                      et al.), slumped sad posture (Michalak). Chosen
head_pitch      -4     16     2      0        10      sadness neck flexion (Gross et al.). Chosen values
bounce (m)      .028   .005   .020   .012     .012    happy "bouncing" (Halovic & Kroos); sad reduced
                                                      vertical head movement (Michalak). Chosen values
shoulder_hunch  -4     14     6      3        7.8     joy shoulder depression / upright (Gross et al.),
                                                      sad slumped (Michalak). Chosen values
stance_knee     15     10     20     13       6.7     angry "stomping" / heavy-footed (Halovic & Kroos;
                                                      Montepare et al. 1987). Chosen values
knee_flex,      as the default table (chosen)
arm_abduction
==============  =====  =====  =====  =======  ======  ====================================================

"sd tot" is the between-gait sd (subject and gait parts together) before clipping. Speed,
cadence and stride take the reported between-person spread (4 x the standard errors of 16
people); the rest keep (about) the default table's. The grounded cadence carries
``GROUNDED_CADENCE_SHARE`` = 47 % of a speed deviation, the share those three sds imply. Not
modelled: Michalak's larger lateral sway of sad walkers, fear (not among the four classes). The
studies report group means of acted or induced emotions; individual perceived emotions (EWalk's
labels) overlap more. ``tests/test_synthetic_grounded.py`` holds the generated walkers to these
figures and orderings.

Modes: ``"cycle"`` (like EWalk): root-centred (joint 0 is exactly 0), heading 0, no translation.
``"walk"`` (like NTU): a global trajectory over the floor y = 0 (path centred at a random point
within 2 m of the origin), random initial heading, gently curving path (yaw rate up to 20 deg/s,
slowly varying), body facing the path tangent, pelvis height from the stance leg plus bounce.

Capture (``capture``, cycle mode; None = off, today's walkers): "varied" or a mapping of knobs
passes every gait through a randomised capture system, body and clock (``ewarenet.data.capture``:
Kinect-like, retargeted-mocap-like and EWalk-like skeletons and joint placement, body pitch,
capture rate and clock error, tracking noise, dropped joints filled and masked, heading, turns,
pace changes). Its draws come from their own stream, so the walkers' styles are unchanged.

Emotion in the future (``emotion_future``, walk mode only; 0 = off, today's walkers bit for bit):
the walkers above carry their emotion only in the gait an encoder observes, so knowing the
emotion cannot help a forecaster beyond that gait. With ``emotion_future = k > 0`` each walker
changes its motion once, at a random time uniform in ``EVENT_RANGE`` of the walk (1-4 s of a
150-frame walk, so inside the future of some 30 + 30 windows), easing in over ``FUTURE_RAMP``
seconds, in an emotion-dependent way (``FUTURE_TABLE``, at k = 1):

=======  ===========================  =================================================
emotion  speed after the change       heading after the change
=======  ===========================  =================================================
happy    x exp(+-U(0.10, 0.25)):       an added turn of +-U(10, 30) deg/s (random sign)
         10-28 % faster or 10-22 % slower
sad      x exp(-0.357) = x 0.70       unchanged (keeps curving as before)
angry    unchanged                    straightens: the ongoing yaw rate is removed
neutral  unchanged                    unchanged
=======  ===========================  =================================================

k scales the log speed change and the added turn; the share of the yaw rate removed is
min(1, k). Cadence scales with the speed (the stride length stays), so feet do not slide. Only
"sad walkers slow down" echoes a reported finding (sad gaits are slower, in the studies above);
those studies compare whole gaits between emotion conditions, not changes within a walk. "Angry
keep speed and heading" and "happy vary more" are chosen directions, and every magnitude here
is chosen, not fitted: a controlled check of emotion gating, not a model of real pedestrians.
Frames before the change are exactly those of ``emotion_future = 0``; the change is drawn after
everything else from the same seed, so the same seed gives the same walkers and change times at
every k.

``emotion_future_mode = "recurring"`` (the sharper check): one change reaches the future of only
about a quarter of the 30 + 30 windows (stride 15) and is visible in the observation of the later
ones, so a forecaster gains little from knowing the emotion. Recurring, the same changes come as
episodes: each eases in over ``FUTURE_RAMP``, holds ``RECUR_HOLD`` and eases back out (the walker
returns to its own speed; a turn keeps the heading it reached), the next starting 1-2 s
(``RECUR_GAP``) after the one before, the first within the first gap; happy walkers draw size and
sign afresh per episode. An episode starts inside the future of about two windows in three and
overlaps the future of every window, and what it does depends on the emotion, not on what the
observed second shows, so a gate that uses emotion has something to gain in most windows. Its
timing and sizes are chosen for that test, not taken from any study: a controlled check of the
mechanism (``scripts/gate_check.py``), not evidence about real pedestrians.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import capture as _capture
from .records import GaitRecord, ReadResult
from .skeleton import EMOTIONS, NUM_EMOTIONS, NUM_JOINTS, PARENTS

MODES = ("cycle", "walk")

# name: ((happy, sad, angry, neutral) means, subject sd, gait sd, (lo, hi) clip range)
STYLE_TABLE: dict[str, tuple[tuple[float, float, float, float], float, float, tuple[float, float]]] = {
    "speed":          ((1.40, 0.90, 1.50, 1.25), 0.16, 0.13, (0.5, 2.2)),
    "cadence":        ((1.95, 1.60, 2.10, 1.85), 0.12, 0.09, (1.0, 2.7)),
    "arm_swing":      ((26.0, 10.0, 24.0, 18.0), 7.0, 6.0, (3.0, 50.0)),
    "elbow_flex":     ((18.0, 12.0, 32.0, 16.0), 9.0, 8.0, (3.0, 90.0)),
    "arm_abduction":  ((7.0, 3.0, 12.0, 6.0), 4.5, 4.0, (0.0, 30.0)),
    "trunk_lean":     ((1.0, 11.0, 6.0, 3.0), 4.5, 4.0, (-10.0, 35.0)),
    "head_pitch":     ((-6.0, 15.0, 2.0, 0.0), 8.0, 6.5, (-30.0, 45.0)),
    "bounce":         ((0.025, 0.006, 0.020, 0.012), 0.009, 0.008, (0.0, 0.06)),
    "knee_flex":      ((62.0, 50.0, 58.0, 57.0), 6.0, 5.0, (35.0, 75.0)),
    "stance_knee":    ((15.0, 9.0, 20.0, 13.0), 5.0, 4.5, (0.0, 35.0)),
    "shoulder_hunch": ((0.0, 14.0, 7.0, 3.0), 6.0, 5.0, (-10.0, 35.0)),
}
STYLE_NAMES: tuple[str, ...] = tuple(STYLE_TABLE)

# style="grounded": the same parameters, anchored where a published figure was found and with the
# between-person spread those figures show (module docstring, "Grounded style"). Cadence's own sd
# is smaller than its total because GROUNDED_CADENCE_SHARE of the speed deviation goes into it.
GROUNDED_TABLE: dict[str, tuple[tuple[float, float, float, float], float, float, tuple[float, float]]] = {
    "speed":          ((1.45, 1.00, 1.45, 1.26), 0.24, 0.14, (0.4, 2.3)),
    "cadence":        ((2.00, 1.80, 2.10, 1.95), 0.15, 0.10, (1.0, 2.8)),
    "arm_swing":      ((26.0, 10.0, 26.0, 18.0), 8.0, 6.0, (2.0, 55.0)),
    "elbow_flex":     ((20.0, 12.0, 32.0, 16.0), 10.0, 8.0, (3.0, 90.0)),
    "arm_abduction":  STYLE_TABLE["arm_abduction"],
    "trunk_lean":     ((-2.0, 10.0, 5.0, 3.0), 5.0, 4.0, (-15.0, 35.0)),
    "head_pitch":     ((-4.0, 16.0, 2.0, 0.0), 8.0, 6.5, (-30.0, 45.0)),
    "bounce":         ((0.028, 0.005, 0.020, 0.012), 0.009, 0.008, (0.0, 0.07)),
    "knee_flex":      STYLE_TABLE["knee_flex"],
    "stance_knee":    ((15.0, 10.0, 20.0, 13.0), 5.0, 4.5, (0.0, 35.0)),
    "shoulder_hunch": ((-4.0, 14.0, 6.0, 3.0), 6.0, 5.0, (-15.0, 35.0)),
}
STYLE_TABLES = {"default": STYLE_TABLE, "grounded": GROUNDED_TABLE}
# The between-person sds of speed (22 %), cadence (14 %) and stride length (15 % of the mean) that
# the grounded table matches imply log cadence and log speed correlate at 0.74, i.e. cadence
# carries about 47 % of a (log) speed deviation: var(stride) = var(speed) + var(cadence) - 2 cov.
GROUNDED_CADENCE_SHARE = 0.47

# Segment lengths as fractions of body height (after Winter, Biomechanics of Human Movement).
SEGMENTS: dict[str, float] = {
    "pelvis_half": 0.058, "thigh": 0.245, "shin": 0.246, "lower_trunk": 0.140,
    "upper_trunk": 0.170, "neck_head": 0.090, "shoulder_half": 0.105,
    "upper_arm": 0.186, "forearm": 0.146,
}
ANKLE_HEIGHT = 0.03            # ankle joint above the floor at foot flat, fraction of height
SEGMENT_NOISE = 0.03           # relative per-subject noise on each segment
# segment of the bone ending at each joint (joint 0 has none)
_JOINT_SEGMENT = (None, "lower_trunk", "upper_trunk", "neck_head",
                  "shoulder_half", "upper_arm", "forearm", "shoulder_half", "upper_arm", "forearm",
                  "pelvis_half", "thigh", "shin", "pelvis_half", "thigh", "shin")

_HIP_MEAN = np.deg2rad(3.0)      # mean thigh flexion from vertical
_HIP_ADDUCTION = np.deg2rad(2.0)  # legs converge a little: step width < hip width
_ARM_LAG = 0.25                  # rad; arm swing trails the opposite leg slightly
_MAX_YAW_RATE = 20.0             # deg/s in walk mode
CADENCE_SHARE = 0.6              # share of a speed deviation carried by cadence
CADENCE_SHARES = {"default": CADENCE_SHARE, "grounded": GROUNDED_CADENCE_SHARE}
COMPLIANCE = 0.6                 # share of the rigid-leg pelvis drop that is kept

# emotion_future at strength 1, per emotion (paper order): (log speed change, (lo, hi) of an
# added random-sign log speed change, (lo, hi) of an added random-sign turn rate in deg/s, share
# of the ongoing yaw rate removed). Chosen directions, not fitted magnitudes (module docstring).
FUTURE_TABLE: dict[str, tuple[float, tuple[float, float], tuple[float, float], float]] = {
    "happy":   (0.0, (0.10, 0.25), (10.0, 30.0), 0.0),
    "sad":     (float(np.log(0.7)), (0.0, 0.0), (0.0, 0.0), 0.0),
    "angry":   (0.0, (0.0, 0.0), (0.0, 0.0), 1.0),
    "neutral": (0.0, (0.0, 0.0), (0.0, 0.0), 0.0),
}
EVENT_RANGE = (0.2, 0.8)         # once: change time, as fractions of the walk's duration
FUTURE_RAMP = 0.5                # s over which a change eases in (recurring: and back out)
FUTURE_MODES = ("once", "recurring")
RECUR_GAP = (1.0, 2.0)           # recurring: s between the starts of successive episodes
RECUR_HOLD = 0.0                 # recurring: s an episode holds between easing in and out


@dataclass
class SyntheticGaits:
    gaits: np.ndarray      # (N, T, 16, 3) float32
    emotion: np.ndarray    # (N,) int64, canonical order
    subject: np.ndarray    # (N,) int64
    heading: np.ndarray    # (N,) float32, initial heading in degrees (0 in cycle mode)
    fps: float
    style: dict[str, np.ndarray]  # per-gait style parameters actually used, each (N,)
    # emotion_future > 0 only: per-gait change "time" (s), "speed_factor", "turn_rate" (deg/s)
    # and "straighten" (share of the yaw rate removed), each (N,) (recurring: (N, E), time inf for an
    # unused slot); None when off
    future: dict[str, np.ndarray] | None = None
    # capture randomisation only (``capture``): (N, T, 16) True where the joint was tracked (dropped
    # joints are filled by interpolation and False here), and the per-gait capture parameters
    mask: np.ndarray | None = None
    capture: dict | None = None


def _check_emotions(emotions, n: int) -> np.ndarray:
    e = np.asarray(emotions)
    if e.shape != (n,):
        raise ValueError(f"emotions must have shape ({n},), got {e.shape}")
    if e.dtype == bool or not (np.issubdtype(e.dtype, np.integer) or np.issubdtype(e.dtype, np.floating)):
        raise ValueError(f"emotions must be integer labels, got dtype {e.dtype}")
    if np.issubdtype(e.dtype, np.floating) and not np.all(np.isfinite(e) & (e == np.round(e))):
        raise ValueError("emotions must be integer labels")
    e = e.astype(np.int64)
    bad = (e < 0) | (e >= NUM_EMOTIONS)
    if bad.any():
        raise ValueError(f"emotion labels must be in 0..{NUM_EMOTIONS - 1} {EMOTIONS}, "
                         f"got {int(e[bad][0])} at index {int(np.argmax(bad))}")
    return e


def _bump(x: np.ndarray, centre: float, kappa: float) -> np.ndarray:
    """Smooth periodic bump in [0, 1] peaking at ``centre`` (von Mises shape)."""
    return np.exp(kappa * (np.cos(x - centre) - 1.0))


def _knee_flexion(phi: np.ndarray, swing: np.ndarray, stance: np.ndarray) -> np.ndarray:
    """Knee flexion (rad, >= 0) over the leg phase ``phi`` (hip angle = A sin phi).

    Heel strike is near phi = pi/2 (hip most flexed); the loading-response bump follows it
    (~15 % of the cycle) and the big swing bump peaks just before mid-swing (~72 %)."""
    return swing * _bump(phi, -0.2, 2.5) + stance * _bump(phi, 0.5 * np.pi + 0.95, 4.0)


def _limb_dir(side: float, abduction: np.ndarray, flexion: np.ndarray) -> np.ndarray:
    """Unit vector hanging down, swung forward (-z) by ``flexion`` and out to ``side`` (-1 left,
    +1 right) by ``abduction``; both in rad, gravity-referenced."""
    ca = np.cos(abduction)
    return np.stack([side * np.sin(abduction) * np.ones_like(flexion),
                     -ca * np.cos(flexion), -ca * np.sin(flexion)], -1)


def _up_dir(lean: np.ndarray) -> np.ndarray:
    """Unit vector up, tilted forward (-z) by ``lean`` rad."""
    return np.stack([np.zeros_like(lean), np.cos(lean), -np.sin(lean)], -1)


def _yaw(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate vectors ``(..., 3)`` about +y by ``angle`` rad (``skeleton.rotation_y`` convention)."""
    c, s = np.cos(angle), np.sin(angle)
    x, z = v[..., 0], v[..., 2]
    return np.stack([c * x + s * z, v[..., 1], -s * x + c * z], -1)


def _side_dir(side: float, yaw: np.ndarray, forward: np.ndarray | float = 0.0,
              down: float = 0.0) -> np.ndarray:
    """Unit vector out to ``side`` (-1 left, +1 right), turned ``forward`` (rad, toward -z, the
    same for both sides), tilted ``down`` (rad), then yawed by ``yaw`` (rad, broadcast shape)."""
    forward = np.broadcast_to(forward, np.shape(yaw))
    v = np.stack([side * np.cos(forward) * np.cos(down), np.full(np.shape(yaw), -np.sin(down)),
                  -np.sin(forward) * np.cos(down)], -1)
    return _yaw(v, yaw)


def _leg_angles(phi: np.ndarray, st: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Thigh angle from vertical (gravity-referenced, + = forward) and knee flexion (>= 0: the
    knee flexes one way only; shin angle = thigh - knee), rad, for leg phase ``phi`` (n, P)."""
    hip = _HIP_MEAN + st["hip_amplitude"][:, None] * np.sin(phi)
    knee = _knee_flexion(phi, np.deg2rad(st["knee_flex"])[:, None], np.deg2rad(st["stance_knee"])[:, None])
    return hip, knee


def _reach(phi: np.ndarray, st: dict[str, np.ndarray], seg: dict[str, np.ndarray]) -> np.ndarray:
    """How far below the hips the lower foot is, at left-leg phase ``phi`` (n, P)."""
    def one(p):
        hip, knee = _leg_angles(p, st)
        vertical = seg["thigh"][:, None] * np.cos(hip) + seg["shin"][:, None] * np.cos(hip - knee)
        return np.cos(_HIP_ADDUCTION) * vertical
    return np.maximum(one(phi), one(phi + np.pi))


def _pose_chunk(st: dict[str, np.ndarray], seg: dict[str, np.ndarray], phase0: np.ndarray,
                t: np.ndarray, walk: dict[str, np.ndarray] | None) -> np.ndarray:
    """Joint positions ``(n, T, 16, 3)`` float32 for one chunk of gaits (all arrays are per gait)."""
    col = lambda a: np.asarray(a, np.float64)[:, None]  # noqa: E731  (n,) -> (n, 1) for broadcasting
    rad = np.deg2rad
    warp = None if walk is None or "event_time" not in walk else _future_warp(t, walk)
    tau = np.atleast_2d(t) if warp is None else warp[1]  # gait time: cadence follows the speed change
    phi = 2.0 * np.pi * col(st["cadence"] / 2.0) * tau + col(phase0)  # left-leg phase (n, T)
    phi_l, phi_r = phi, phi + np.pi                                           # legs in antiphase
    two = 2.0 * phi  # the trunk nods once per step

    th_l, kn_l = _leg_angles(phi_l, st)
    th_r, kn_r = _leg_angles(phi_r, st)
    pelvis_yaw = -col(rad(3.0 + 0.1 * st["arm_swing"])) * np.sin(phi)  # hip of the forward leg leads
    girdle_yaw = col(rad(2.0 + 0.12 * st["arm_swing"])) * np.sin(phi)   # shoulders counter-rotate

    # trunk: lean (with a small nod at each heel strike), thoracic flexion grows with the hunch
    lean = col(rad(st["trunk_lean"])) - rad(1.0) * np.cos(two)
    upper = lean + col(rad(0.5 * st["shoulder_hunch"]))
    head = upper + col(rad(5.0 + st["head_pitch"]))
    hunch = col(rad(st["shoulder_hunch"]))

    # arms swing opposite to the same-side leg; elbows bend more on the forward swing
    arm_amp = col(rad(st["arm_swing"]))
    arm_mean = col(rad(2.0 + 0.3 * st["shoulder_hunch"]))
    swing_l = -np.sin(phi - _ARM_LAG)
    al_l, al_r = arm_mean + arm_amp * swing_l, arm_mean - arm_amp * swing_l
    el0 = col(rad(st["elbow_flex"]))
    el_l, el_r = el0 + 0.5 * arm_amp * (1.0 + swing_l) / 2.0, el0 + 0.5 * arm_amp * (1.0 - swing_l) / 2.0
    abd = col(rad(st["arm_abduction"]))

    drop = rad(4.0)  # shoulder joints sit a little below the neck joint
    dirs = {  # unit direction of the bone ending at each joint; legs adduct toward the midline
        1: _up_dir(lean), 2: _up_dir(upper), 3: _up_dir(head),
        4: _side_dir(-1.0, girdle_yaw, hunch, drop), 5: _limb_dir(-1.0, abd, al_l),
        6: _limb_dir(-1.0, abd, al_l + el_l),
        7: _side_dir(1.0, girdle_yaw, hunch, drop), 8: _limb_dir(1.0, abd, al_r),
        9: _limb_dir(1.0, abd, al_r + el_r),
        10: _side_dir(-1.0, pelvis_yaw), 11: _limb_dir(1.0, _HIP_ADDUCTION, th_l),
        12: _limb_dir(1.0, _HIP_ADDUCTION, th_l - kn_l),
        13: _side_dir(1.0, pelvis_yaw), 14: _limb_dir(-1.0, _HIP_ADDUCTION, th_r),
        15: _limb_dir(-1.0, _HIP_ADDUCTION, th_r - kn_r),
    }
    n, T = phi.shape
    local = np.zeros((n, T, NUM_JOINTS, 3))
    for j in range(1, NUM_JOINTS):  # parents precede children in PARENTS
        local[:, :, j] = local[:, :, PARENTS[j]] + seg[_JOINT_SEGMENT[j]][:, None, None] * dirs[j]

    if walk is None:  # root-centred cycle, already facing -z
        return local.astype(np.float32)

    # Pelvis height: the stance leg (the one reaching lowest) sets it, softened by COMPLIANCE (a
    # rigid compass gait bobs more than people do; the rest is heel rise at double support), plus
    # the style's bounce once per step, highest at mid-stance. The lowest foot is lifted by
    # clearance - min(clearance) >= 0 over the stride: feet touch the floor once per step and
    # never sink below it.
    grid = np.linspace(0.0, 2.0 * np.pi, 49)[None, :-1] + col(phase0)

    def lift(p):
        return COMPLIANCE * _reach(p, st, seg) + col(st["bounce"]) * 0.5 * (1.0 + np.cos(2.0 * p))

    clearance = (lift(grid) - _reach(grid, st, seg)).min(1, keepdims=True)
    height = col(seg["ankle"]) + lift(phi) - clearance
    sway = col(0.1 * seg["pelvis_half"]) * np.cos(phi)      # pelvis shifts over the stance foot

    dt = t[1] - t[0]
    hd = col(walk["heading"]) + col(walk["yaw_rate"]) * t + col(walk["yaw_wobble"] / walk["wobble_omega"]) * (
        np.cos(col(walk["wobble_phase"])) - np.cos(col(walk["wobble_omega"]) * t + col(walk["wobble_phase"])))
    step = col(st["speed"]) * dt
    x, z = base_x, base_z = _path(hd, step)
    if warp is not None:
        speed, turn = warp[0], warp[2]
        hd = hd + turn
        x, z = _path(hd, step * 0.5 * (speed[:, 1:] + speed[:, :-1]))
    h = rad(hd)
    # the path's mean lies at the random centre: coordinates stay small, so float32 keeps bone
    # lengths constant to a few 1e-6 (relative) even for long walks. The unchanged path sets the
    # offset, so an emotion change leaves the frames before it exactly as they were.
    x = x - base_x.mean(1, keepdims=True) + col(walk["cx"])
    z = z - base_z.mean(1, keepdims=True) + col(walk["cz"])
    side = _yaw(np.stack([sway, 0.0 * sway, 0.0 * sway], -1), h)
    root = np.stack([x, height, z], -1) + side
    world = _yaw(local, h[:, :, None]) + root[:, :, None, :]
    return world.astype(np.float32)


def _path(hd: np.ndarray, step: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Uncentred floor path x, z (n, T) from headings ``hd`` (deg, n x T) and per-frame step
    lengths ``step`` (n x 1 or n x T-1), by the midpoint rule."""
    h_mid = np.deg2rad(0.5 * (hd[:, 1:] + hd[:, :-1]))
    zero = np.zeros((hd.shape[0], 1))
    x = np.concatenate([zero, np.cumsum(-np.sin(h_mid) * step, 1)], 1)
    z = np.concatenate([zero, np.cumsum(-np.cos(h_mid) * step, 1)], 1)
    return x, z


def _cumulative(rate: np.ndarray, dt: float) -> np.ndarray:
    """Trapezoid integral of ``rate`` (n, T) from the first frame; exactly 0 while rate is 0."""
    return np.concatenate([np.zeros((rate.shape[0], 1)),
                           np.cumsum(0.5 * (rate[:, 1:] + rate[:, :-1]) * dt, 1)], 1)


def _ease(x: np.ndarray) -> np.ndarray:
    """Smoothstep from 0 to 1 over ``x`` in [0, FUTURE_RAMP] s: no jerk at either end."""
    u = np.clip(x / FUTURE_RAMP, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _future_warp(t: np.ndarray, walk: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The emotion change (``emotion_future``): speed factor (n, T), warped gait time (n, T, s)
    and added heading (n, T, deg); exactly 1, t and 0 before each walker's first change.

    Each walker has E changes (``event_time`` (n, E); inf = none), each easing in from its time and
    back out after ``event_hold`` (n, E; inf = never, the ``once`` mode). Changes never overlap."""
    col = lambda a: np.asarray(a, np.float64)[:, None]  # noqa: E731
    per = lambda a: np.asarray(a, np.float64)[:, :, None]  # noqa: E731  (n, E) -> (n, E, 1)
    start, tt = per(walk["event_time"]), t[None, None, :]
    ease = _ease(tt - start) - _ease(tt - start - FUTURE_RAMP - per(walk["event_hold"]))  # (n, E, T)
    speed = np.exp((per(np.log(walk["speed_factor"])) * ease).sum(1))
    dt = float(t[1] - t[0])
    # heading rate of the unchanged walk (derivative of its heading in _pose_chunk), deg/s
    rate = col(walk["yaw_rate"]) + col(walk["yaw_wobble"]) * np.sin(
        col(walk["wobble_omega"]) * t + col(walk["wobble_phase"]))
    turn = _cumulative((ease * (per(walk["turn_rate"]) - per(walk["straighten"]) * rate[:, None, :])).sum(1), dt)
    return speed, t[None, :] + _cumulative(speed - 1.0, dt), turn


def _draw_future(rng: np.random.Generator, emotion: np.ndarray, strength: float,
                 duration: float, mode: str = "once") -> dict[str, np.ndarray]:
    """Per-gait emotion changes at ``strength`` (``FUTURE_TABLE`` scaled; see the module docstring),
    each array (n, E): E = 1 change for good (``once``) or a train of episodes (``recurring``)."""
    table = [FUTURE_TABLE[e] for e in EMOTIONS]
    n = len(emotion)
    if mode == "once":
        time = rng.uniform(*EVENT_RANGE, n)[:, None] * duration
        hold = np.full_like(time, np.inf)
    else:   # episodes 1-2 s apart, the first within one gap of the walk's start
        gaps = rng.uniform(*RECUR_GAP, (n, int(np.ceil(duration / RECUR_GAP[0])) + 1))
        time = np.cumsum(gaps, 1) - rng.uniform(0.0, 1.0, (n, 1)) * gaps[:, :1]
        time = np.where(time < duration, time, np.inf)                           # inf: no change
        hold = np.full_like(time, RECUR_HOLD)
    u_speed, u_turn = rng.uniform(0.0, 1.0, (2, *time.shape))
    sign_speed, sign_turn = rng.choice([-1.0, 1.0], (2, *time.shape))
    row = lambda i: np.array([r[i] for r in table])[emotion][:, None]  # noqa: E731  per gait (n, 1)

    def spread(i, u, sign):
        lo, hi = np.array([r[i] for r in table]).T
        return sign * (lo[emotion][:, None] + u * (hi[emotion] - lo[emotion])[:, None])

    used = np.isfinite(time)    # unused slots change nothing
    log_speed = np.where(used, row(0) + spread(1, u_speed, sign_speed), 0.0)
    return {"event_time": time, "event_hold": hold, "speed_factor": np.exp(strength * log_speed),
            "turn_rate": np.where(used, strength * spread(2, u_turn, sign_turn), 0.0),
            "straighten": np.where(used, np.minimum(1.0, strength * row(3)), 0.0)}


def generate_gaits(n: int, seed: int = 0, *, frames: int = 75, fps: float = 30.0, mode: str = "cycle",
                   emotions: np.ndarray | None = None, gaits_per_subject: int = 4,
                   style_noise: float = 1.0, emotion_future: float = 0.0, emotion_future_mode: str = "once",
                   style: str = "default", capture=None) -> SyntheticGaits:
    """Generate ``n`` procedural walkers; deterministic for a given seed and arguments.

    ``emotions``: per-gait labels in ``skeleton.EMOTIONS`` order; None gives balanced labels
    (0..3 cycled, then shuffled). Subjects each walk ``gaits_per_subject`` gaits (of different
    emotions when the labels are balanced, like EWalk's actors). The same seed draws the same
    walkers in both modes; "walk" only adds the trajectory. ``style["yaw_rate"]`` is the constant
    part of the turning rate (deg/s), ``style["phase"]`` the initial gait phase (rad).
    ``emotion_future`` (walk mode): strength of the emotion-dependent change of motion within each
    walk (module docstring); 0 = off, 1 = the documented default strength.
    ``emotion_future_mode``: ``"once"`` (one change for good) or ``"recurring"`` (an episode of the
    same change every 1-2 s); no effect while ``emotion_future`` is 0.
    ``style``: the style table, "default" (``STYLE_TABLE``) or "grounded" (``GROUNDED_TABLE``).
    ``capture`` (cycle mode): None = off; "varied" or a mapping of knobs passes every gait through a
    randomised capture (``ewarenet.data.capture``); ``mask`` and ``capture`` then hold what it did.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 2:
        raise ValueError(f"frames must be an integer >= 2, got {frames!r}")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be positive, got {fps!r}")
    if isinstance(gaits_per_subject, bool) or not isinstance(gaits_per_subject, (int, np.integer)) \
            or gaits_per_subject < 1:
        raise ValueError(f"gaits_per_subject must be a positive integer, got {gaits_per_subject!r}")
    if not np.isfinite(style_noise) or style_noise < 0:
        raise ValueError(f"style_noise must be >= 0, got {style_noise!r}")
    number = (int, float, np.integer, np.floating)
    if isinstance(emotion_future, bool) or not isinstance(emotion_future, number) \
            or not np.isfinite(emotion_future) or emotion_future < 0:
        raise ValueError(f"emotion_future must be a number >= 0, got {emotion_future!r}")
    if emotion_future_mode not in FUTURE_MODES:
        raise ValueError(f"emotion_future_mode must be one of {FUTURE_MODES}, got {emotion_future_mode!r}")
    if emotion_future > 0 and mode != "walk":
        raise ValueError(f"emotion_future changes a walker's path: it needs mode='walk', got mode={mode!r}")
    if style not in STYLE_TABLES:
        raise ValueError(f"style must be one of {tuple(STYLE_TABLES)}, got {style!r}")
    knobs = _capture.resolve(capture)
    if knobs is not None and mode != "cycle":
        raise ValueError(f"capture randomisation re-poses root-centred cycles: it needs mode='cycle', "
                         f"got mode={mode!r}")
    table, share = STYLE_TABLES[style], CADENCE_SHARES[style]   # (``style`` is reused below)
    n, frames, fps = int(n), int(frames), float(fps)
    rng = np.random.default_rng(seed)

    subject = np.arange(n, dtype=np.int64) // gaits_per_subject
    if emotions is None:
        emotion = np.arange(n, dtype=np.int64) % NUM_EMOTIONS
        order = rng.permutation(n)  # shuffle gaits, keeping each subject's set of emotions
        emotion, subject = emotion[order], subject[order]
    else:
        emotion = _check_emotions(emotions, n)
    n_subj = int(subject.max()) + 1

    # bodies: one height and set of proportions per subject
    height = np.clip(rng.normal(1.70, 0.09, n_subj), 1.40, 2.05)
    prop = np.clip(rng.normal(0.0, SEGMENT_NOISE, (n_subj, len(SEGMENTS))), -3 * SEGMENT_NOISE,
                   3 * SEGMENT_NOISE)
    if knobs is not None:  # wider bodies, from the capture's own stream: the styles stay the same
        cap_rng = np.random.default_rng([seed, 2])
        height, prop = _capture.draw_bodies(cap_rng, n_subj, knobs, SEGMENTS)
    body = {k: height * f * (1.0 + prop[:, i]) for i, (k, f) in enumerate(SEGMENTS.items())}
    body["ankle"] = height * ANKLE_HEIGHT

    # style = emotion mean + idiosyncratic subject offset + gait noise
    z_subj = rng.standard_normal((n_subj, len(STYLE_NAMES)))
    z_gait = rng.standard_normal((n, len(STYLE_NAMES)))
    style: dict[str, np.ndarray] = {}
    for i, (k, (means, sd_s, sd_g, (lo, hi))) in enumerate(table.items()):
        v = np.asarray(means)[emotion] + style_noise * (sd_s * z_subj[subject, i] + sd_g * z_gait[:, i])
        style[k] = np.clip(v, lo, hi)
    # people walk faster by lengthening AND quickening their steps: CADENCE_SHARE of a gait's
    # speed deviation goes into cadence, so fast walkers do not take implausibly long strides
    v_mean = np.asarray(table["speed"][0])[emotion]
    c_mean = np.asarray(table["cadence"][0])[emotion]
    coupled = style["cadence"] + share * (style["speed"] - v_mean) * c_mean / v_mean
    style["cadence"] = np.clip(coupled, *table["cadence"][3])
    leg = body["thigh"][subject] + body["shin"][subject]
    step_len = style["speed"] / style["cadence"]
    # feet are about 2 L cos(mean) sin(A) apart at heel strike: pick A so the steps cover the ground
    sin_amp = step_len / (2.0 * leg * np.cos(_HIP_MEAN))
    style["hip_amplitude"] = np.arcsin(np.clip(sin_amp, 0.05, np.sin(np.deg2rad(35))))
    phase0 = rng.uniform(0.0, 2.0 * np.pi, n)

    walk = None
    heading = np.zeros(n)
    if mode == "walk":
        heading = rng.uniform(0.0, 360.0, n)
        wobble = rng.uniform(0.0, 5.0, n)  # slowly varying yaw rate, |rate| <= 20 deg/s overall
        walk = {
            "heading": heading, "cx": rng.uniform(-2.0, 2.0, n), "cz": rng.uniform(-2.0, 2.0, n),
            "yaw_rate": rng.uniform(-1.0, 1.0, n) * (_MAX_YAW_RATE - wobble), "yaw_wobble": wobble,
            "wobble_omega": 2.0 * np.pi / rng.uniform(4.0, 10.0, n),
            "wobble_phase": rng.uniform(0, 2 * np.pi, n),
        }
        if emotion_future > 0:  # drawn last: every earlier draw, hence the walkers, is unchanged
            walk.update(_draw_future(rng, emotion, float(emotion_future), (frames - 1) / fps,
                                     emotion_future_mode))

    t = np.arange(frames) / fps
    gaits = np.empty((n, frames, NUM_JOINTS, 3), np.float32)
    cap, mask = None, None
    if knobs is not None:  # each gait is posed at its own capture times (ewarenet.data.capture)
        cap = _capture.draw(cap_rng, n, knobs)
        cap["mean_bones"] = _mean_bones(float(knobs["height"][0]))
        mask = np.empty((n, frames, NUM_JOINTS), bool)
    chunk = max(1, 200_000 // (frames if cap is None else 4 * frames))  # bounded float64 temporaries
    for a in range(0, n, chunk):
        sl = slice(a, min(n, a + chunk))
        st = {k: v[sl] for k, v in style.items()}
        sg = {k: v[subject[sl]] for k, v in body.items()}
        if cap is None:
            wk = None if walk is None else {k: v[sl] for k, v in walk.items()}
            gaits[sl] = _pose_chunk(st, sg, phase0[sl], t, wk)
            continue

        def pose(rows, times, st=st, sg=sg, ph=phase0[sl]):
            return _pose_chunk({k: v[rows] for k, v in st.items()}, {k: v[rows] for k, v in sg.items()},
                               ph[rows], times, None)
        gaits[sl], mask[sl] = _capture.apply(pose, frames, fps, cap, np.arange(sl.start, sl.stop))

    style["hip_amplitude"] = np.rad2deg(style["hip_amplitude"])
    style.update(stride_length=2.0 * step_len, height=height[subject], phase=phase0,
                 yaw_rate=np.zeros(n) if walk is None else walk["yaw_rate"])
    future = None
    if walk is not None and "event_time" in walk:
        once = emotion_future_mode == "once"   # once: one change per gait, arrays (N,); else (N, E)
        future = {"time": walk["event_time"], **{k: walk[k] for k in ("speed_factor", "turn_rate", "straighten")}}
        future = {k: (v[:, 0] if once else v).astype(np.float32) for k, v in future.items()}
    return SyntheticGaits(gaits=gaits, emotion=emotion.astype(np.int64), subject=subject.astype(np.int64),
                          heading=heading.astype(np.float32), fps=fps,
                          style={k: np.asarray(v, np.float32) for k, v in style.items()}, future=future,
                          mask=mask, capture=cap)


def _mean_bones(height: float) -> np.ndarray:
    """Bone lengths (16; index 0 unused) of a walker of ``height`` with the mean proportions."""
    return np.array([0.0] + [height * SEGMENTS[_JOINT_SEGMENT[j]] for j in range(1, NUM_JOINTS)])


def _record_future(change: dict[str, np.ndarray], start: float) -> dict:
    """A gait's change(s) for its record: times from the record's first frame; floats for ``once``,
    lists of the changes that happen for ``recurring``."""
    if np.ndim(change["time"]) == 0:
        return {k: float(v) for k, v in change.items()} | {"time": float(change["time"]) - start}
    used = np.isfinite(change["time"])
    return {k: [float(x) for x in v[used]] for k, v in change.items()} | {
        "time": [float(x) - start for x in change["time"][used]]}


def synthetic_emotion_records(n: int = 2000, seed: int = 0, *, frames: int = 75, fps: float = 30.0,
                              mode: str = "cycle", gaits_per_subject: int = 4, style_noise: float = 1.0,
                              min_frames: int | None = None, emotion_future: float = 0.0,
                              emotion_future_mode: str = "once", style: str = "default",
                              capture=None) -> ReadResult:
    """``generate_gaits`` as a ``ReadResult`` of ``GaitRecord``s (balanced emotions).

    With ``min_frames`` each record is a random window of random length in
    ``[min_frames, frames]`` (seeded), mimicking EWalk's variable-length gaits. ``emotion_future``:
    see ``generate_gaits``; when on, ``meta["future"]`` holds the walker's change (time in s from
    the record's first frame). ``style`` and ``capture``: see ``generate_gaits``; with a capture,
    each record's ``mask`` is False where a joint was dropped (and filled) and ``meta["capture"]``
    holds its capture parameters.
    """
    if min_frames is not None:
        if isinstance(min_frames, bool) or not isinstance(min_frames, (int, np.integer)) \
                or not 1 <= min_frames <= frames:
            raise ValueError(f"min_frames must be an integer in [1, frames={frames}], got {min_frames!r}")
    g = generate_gaits(n, seed, frames=frames, fps=fps, mode=mode, gaits_per_subject=gaits_per_subject,
                       style_noise=style_noise, emotion_future=emotion_future,
                       emotion_future_mode=emotion_future_mode, style=style, capture=capture)
    if min_frames is None:
        length, start = np.full(n, frames), np.zeros(n, np.int64)
    else:
        crop = np.random.default_rng([seed, 1])  # own stream: cropping does not change the gaits
        length = crop.integers(min_frames, frames + 1, n)
        start = crop.integers(0, frames - length + 1)
    records = []
    for i in range(n):
        e, s, L = int(g.emotion[i]), int(start[i]), int(length[i])
        key = f"synthetic_{i:05d}_{EMOTIONS[e]}"
        meta = {"mode": mode, "heading": float(g.heading[i]), "start_frame": s,
                "style": {k: float(v[i]) for k, v in g.style.items()}}
        if g.future is not None:
            meta["future"] = _record_future({k: v[i] for k, v in g.future.items()}, s / g.fps)
        mask = None
        if g.capture is not None:
            meta["capture"] = _capture.summary(g.capture, i)
            mask = np.ascontiguousarray(g.mask[i, s:s + L])
        records.append(GaitRecord(
            key=key, gait=np.ascontiguousarray(g.gaits[i, s:s + L]), mask=mask, emotion=e, fps=g.fps,
            subject=f"s{int(g.subject[i]):04d}", sequence=key, source="synthetic", meta=meta))
    return ReadResult(records=records)
