"""Procedural emotional walkers: geometry, conventions, emotion styles and the records wrapper."""
import numpy as np
import pytest

from ewarenet.data import skeleton as sk
from ewarenet.data.records import GaitRecord, ReadResult
from ewarenet.data.synthetic import (STYLE_NAMES, STYLE_TABLE, SyntheticGaits, generate_gaits,
                                synthetic_emotion_records)

HAPPY, SAD, ANGRY, NEUTRAL = (sk.EMOTIONS.index(e) for e in ("happy", "sad", "angry", "neutral"))
LEFT, RIGHT = [4, 5, 6, 10, 11, 12], [7, 8, 9, 13, 14, 15]


@pytest.fixture(scope="module")
def cycle():
    return generate_gaits(800, 11, frames=75, mode="cycle")


@pytest.fixture(scope="module")
def walk():
    return generate_gaits(800, 12, frames=75, mode="walk")


def _angle_diff(a, b):
    return (np.asarray(a) - np.asarray(b) + 180.0) % 360.0 - 180.0


def _per_emotion(values, emotion):
    return np.array([values[emotion == e].mean() for e in range(sk.NUM_EMOTIONS)])


@pytest.mark.parametrize("mode", ["cycle", "walk"])
def test_shapes_and_dtypes(mode):
    g = generate_gaits(10, 0, frames=20, fps=25.0, mode=mode, gaits_per_subject=3)
    assert isinstance(g, SyntheticGaits)
    assert g.gaits.shape == (10, 20, 16, 3) and g.gaits.dtype == np.float32
    assert g.emotion.shape == (10,) and g.emotion.dtype == np.int64
    assert g.subject.shape == (10,) and g.subject.dtype == np.int64
    assert g.heading.shape == (10,) and g.heading.dtype == np.float32
    assert g.fps == 25.0
    assert set(STYLE_NAMES) <= set(g.style)
    for k, v in g.style.items():
        assert v.shape == (10,), k
    assert np.isfinite(g.gaits).all()
    assert sorted(np.bincount(g.subject)) == [1, 3, 3, 3]
    if mode == "cycle":
        assert (g.heading == 0).all()
    else:
        assert ((g.heading >= 0) & (g.heading < 360)).all() and np.ptp(g.heading) > 10


def test_deterministic_by_seed():
    for mode in ("cycle", "walk"):
        a, b = generate_gaits(20, 3, mode=mode), generate_gaits(20, 3, mode=mode)
        c = generate_gaits(20, 4, mode=mode)
        np.testing.assert_array_equal(a.gaits, b.gaits)
        np.testing.assert_array_equal(a.emotion, b.emotion)
        np.testing.assert_array_equal(a.subject, b.subject)
        for k in a.style:
            np.testing.assert_array_equal(a.style[k], b.style[k])
        assert not np.allclose(a.gaits, c.gaits)


def test_balanced_labels_and_subjects(cycle):
    assert list(np.bincount(cycle.emotion, minlength=4)) == [200] * 4
    assert not np.array_equal(cycle.emotion, np.arange(800) % 4)  # shuffled
    g = generate_gaits(10, 1)
    assert sorted(np.bincount(g.emotion, minlength=4)) == [2, 2, 3, 3]
    # like EWalk's actors, each subject walks several gaits, here one of each emotion
    for s in np.unique(cycle.subject):
        assert sorted(cycle.emotion[cycle.subject == s]) == [0, 1, 2, 3]


def test_given_emotions_are_kept():
    labels = np.array([1, 1, 1, 2, 0, 3, 3])
    g = generate_gaits(7, 0, emotions=labels, gaits_per_subject=2)
    np.testing.assert_array_equal(g.emotion, labels)
    np.testing.assert_array_equal(g.subject, [0, 0, 1, 1, 2, 2, 3])


def test_style_noise_zero_gives_the_table_means():
    g = generate_gaits(40, 0, style_noise=0.0)
    for k, (means, *_rest) in STYLE_TABLE.items():
        np.testing.assert_allclose(g.style[k], np.asarray(means, np.float32)[g.emotion], rtol=1e-6, err_msg=k)


@pytest.mark.parametrize("mode", ["cycle", "walk"])
def test_bone_lengths_constant_per_walker_and_differ_between_subjects(mode, cycle, walk):
    g = cycle if mode == "cycle" else walk
    bl = sk.bone_lengths(g.gaits)                       # (N, T, 15)
    np.testing.assert_allclose(bl, np.broadcast_to(bl[:, :1], bl.shape), rtol=1e-5)
    first = bl[:, 0]
    # one body per subject: all of a subject's gaits share the lengths
    for s in np.unique(g.subject)[:20]:
        mine = first[g.subject == s]
        np.testing.assert_allclose(mine, np.broadcast_to(mine[0], mine.shape), rtol=1e-5)
    per_subject = np.stack([first[g.subject == s][0] for s in np.unique(g.subject)])
    assert (per_subject.std(0) / per_subject.mean(0) > 0.02).all()  # every bone varies across subjects
    height = first[:, 0] + first[:, 1] + first[:, 2] + first[:, 10] + first[:, 11]  # trunk+head, thigh, shin
    assert 1.35 < height.mean() < 1.65                   # metres: hip-to-head + leg of a ~1.7 m adult
    left, right = bl[..., [3, 4, 5, 9, 10, 11]], bl[..., [6, 7, 8, 12, 13, 14]]
    np.testing.assert_allclose(left, right, rtol=1e-5)


def test_cycle_mode_conventions(cycle):
    g = cycle.gaits.astype(np.float64)
    assert (cycle.gaits[:, :, 0] == 0).all()             # root exactly zero in every frame
    dev = _angle_diff(sk.body_heading(g), 0.0)
    assert np.abs(dev).max() < 8.0 and np.abs(dev.mean(1)).max() < 2.0  # faces -z
    assert (g[:, :, LEFT, 0].mean((1, 2)) < 0).all() and (g[:, :, RIGHT, 0].mean((1, 2)) > 0).all()
    assert (g[:, :, 3, 1] > 0.4).all() and (g[:, :, [12, 15], 1] < -0.3).all()  # head up, feet down


def test_both_modes_draw_the_same_walkers():
    c, w = generate_gaits(30, 8, mode="cycle"), generate_gaits(30, 8, mode="walk")
    for k in STYLE_NAMES:
        np.testing.assert_array_equal(c.style[k], w.style[k])
    # seen from the walker, frame 0 of the walk is the cycle's frame 0
    local = sk.rotate_y(sk.root_centre(w.gaits[:, :1]), -w.heading)
    np.testing.assert_allclose(local, c.gaits[:, :1], atol=2e-5)


def test_walk_heading_matches_initial_heading():
    g = generate_gaits(300, 5, frames=10, mode="walk")
    mh = sk.motion_heading(g.gaits)
    assert np.isfinite(mh).all()
    assert np.abs(_angle_diff(mh, g.heading)).max() < 10.0
    assert np.abs(_angle_diff(sk.body_heading(g.gaits)[:, 0], g.heading)).max() < 8.0


def test_walk_follows_a_gently_curving_path(walk):
    g = walk.gaits.astype(np.float64)
    # body faces the path tangent: heading of the root's motion over each second vs body heading
    a, b = g[:, 0:30], g[:, 30:60]
    turn = _angle_diff(sk.motion_heading(b), sk.motion_heading(a))
    assert np.abs(turn).max() < 25.0 and np.abs(turn).mean() > 1.0   # |yaw rate| <= ~20 deg/s, not straight
    body = sk.body_heading(g)
    tangent = sk.motion_heading(g[:, 15:45])
    mean_body = np.degrees(np.angle(np.exp(1j * np.radians(body[:, 15:45])).mean(1)))  # circular mean
    assert np.abs(_angle_diff(mean_body, tangent)).max() < 10.0
    start = g[:, 0, 0, [0, 2]]
    assert np.abs(start).max() < 6.0 and start.std(0).min() > 0.5     # random start within a few metres


def test_walk_feet_on_the_floor_and_pelvis_height(walk):
    g = walk.gaits
    feet_y = g[:, :, [12, 15], 1]
    lowest = feet_y.min((1, 2))
    assert lowest.min() >= 0.0 and lowest.max() < 0.08  # the ankle joint touches down, never sinks
    assert (np.ptp(feet_y, axis=1).min(1) > 0.03).all()  # and lifts in swing
    assert (g[:, :, 0, 1] > 0.6).all() and (g[:, :, 0, 1] < 1.2).all()  # pelvis ~0.5 of height


def test_walk_speed_per_emotion(walk):
    g = walk.gaits.astype(np.float64)
    step = np.linalg.norm(np.diff(g[:, :, 0, :][..., [0, 2]], axis=1), axis=-1)
    speed = step.sum(1) / ((g.shape[1] - 1) / walk.fps)
    np.testing.assert_allclose(speed, walk.style["speed"], rtol=0.03)
    m = _per_emotion(speed, walk.emotion)
    assert m[SAD] < m[NEUTRAL] < min(m[HAPPY], m[ANGRY])
    assert 0.8 < m[SAD] < 1.0 and 1.3 < m[HAPPY] < 1.5 and 1.4 < m[ANGRY] < 1.6


@pytest.mark.parametrize("mode", ["cycle", "walk"])
def test_feet_alternate_with_the_step_frequency(mode):
    g = generate_gaits(200, 9, frames=150, mode=mode)
    x = g.gaits.astype(np.float64)
    # forward: the body heading averaged over a second, so the pelvis' own yaw does not count
    a = np.deg2rad(sk.body_heading(x))
    box = np.ones(31) / 31
    smooth = lambda v: np.apply_along_axis(np.convolve, 1, v, box, mode="same")  # noqa: E731
    a = np.arctan2(smooth(np.sin(a)), smooth(np.cos(a)))
    forward = np.stack([-np.sin(a), -np.cos(a)], -1)
    ahead = ((x[:, :, 12] - x[:, :, 15])[..., [0, 2]] * forward).sum(-1)  # left foot ahead of right
    changes = (np.diff(np.sign(ahead), axis=1) != 0).sum(1)
    expected = g.style["cadence"] * (150 - 1) / g.fps               # steps in the clip
    assert np.abs(changes - expected).max() <= 1.5
    assert changes.min() >= 4
    # and by a step length either way
    step = g.style["speed"] / g.style["cadence"]
    assert (ahead.max(1) > 0.5 * step).all() and (ahead.min(1) < -0.5 * step).all()


@pytest.mark.parametrize("mode", ["cycle", "walk"])
def test_arms_swing_opposite_to_the_same_side_leg(mode, cycle, walk):
    g = cycle if mode == "cycle" else walk
    x = g.gaits.astype(np.float64)
    a = np.deg2rad(sk.body_heading(x))

    def fwd(j, ref):  # how far joint j is ahead of joint ref along the body's facing
        d = x[:, :, j] - x[:, :, ref]
        return -np.sin(a) * d[..., 0] - np.cos(a) * d[..., 2]

    for hand, foot in ((6, 12), (9, 15)):
        h, f = fwd(hand, 0), fwd(foot, 0)
        h, f = h - h.mean(1, keepdims=True), f - f.mean(1, keepdims=True)
        corr = (h * f).sum(1) / np.sqrt((h * h).sum(1) * (f * f).sum(1))
        assert np.median(corr) < -0.8 and (corr < 0).mean() > 0.97


def test_emotion_styles_show_in_the_joints(cycle, walk):
    g, e = cycle.gaits.astype(np.float64), cycle.emotion
    # arm swing: forward travel of the hands relative to the shoulders (peak to peak)
    swing = 0.5 * (np.ptp(g[:, :, 6, 2] - g[:, :, 4, 2], axis=1)
                   + np.ptp(g[:, :, 9, 2] - g[:, :, 7, 2], axis=1))
    s = _per_emotion(swing, e)
    assert min(s[HAPPY], s[ANGRY]) > s[NEUTRAL] > s[SAD]
    # trunk lean: root -> neck from vertical, forward positive (forward is -z)
    neck = g[:, :, 2] - g[:, :, 0]
    lean = _per_emotion(np.degrees(np.arctan2(-neck[..., 2], neck[..., 1])).mean(1), e)
    assert lean[SAD] > lean[ANGRY] > lean[HAPPY] and lean[SAD] - lean[HAPPY] > 5
    # head down for sad: head -> forward of the neck
    head = g[:, :, 3] - g[:, :, 2]
    pitch = _per_emotion(np.degrees(np.arctan2(-head[..., 2], head[..., 1])).mean(1), e)
    assert pitch[SAD] > pitch[NEUTRAL] > pitch[HAPPY]
    # elbow flexion (180 - inner angle) largest for angry
    u, f = g[:, :, 5] - g[:, :, 4], g[:, :, 6] - g[:, :, 5]
    cos = (u * f).sum(-1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(f, axis=-1)
    elbow = _per_emotion(np.degrees(np.arccos(np.clip(cos, -1, 1))).mean(1), e)
    assert elbow[ANGRY] > max(elbow[HAPPY], elbow[SAD], elbow[NEUTRAL])
    # bounce: vertical excursion of the pelvis in the walks
    bounce = _per_emotion(np.ptp(walk.gaits[:, :, 0, 1].astype(np.float64), axis=1), walk.emotion)
    assert bounce[HAPPY] > bounce[NEUTRAL] > bounce[SAD] and bounce[ANGRY] > bounce[SAD]
    assert 0.02 < bounce[SAD] and bounce[HAPPY] < 0.12


def test_bounce_adds_to_the_pelvis_excursion(walk):
    # the style's bounce is on top of the stride geometry: regress the pelvis' vertical excursion
    s = {k: v.astype(np.float64) for k, v in walk.style.items()}
    y = np.ptp(walk.gaits[:, :, 0, 1].astype(np.float64), axis=1)
    geometry = s["height"] * (1 - np.cos(np.radians(s["hip_amplitude"])))
    x = np.stack([np.ones_like(y), s["bounce"], geometry, s["stance_knee"], s["knee_flex"]], 1)
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    assert 0.8 < coef[1] < 1.2 and coef[2] > 0.1


def _lda_accuracy(x, y, train):
    mu = np.stack([x[train & (y == k)].mean(0) for k in range(4)])
    xc = x[train] - mu[y[train]]
    ci = np.linalg.inv(xc.T @ xc / len(xc) + 1e-9 * np.eye(x.shape[1]))
    score = x[~train] @ ci @ mu.T - 0.5 * np.sum(mu @ ci * mu, 1)
    return float((score.argmax(1) == y[~train]).mean())


def test_emotions_overlap_but_are_learnable():
    g = generate_gaits(2400, 21, frames=2)  # style only: frames barely matter
    x = np.stack([g.style[k] for k in STYLE_NAMES], 1).astype(np.float64)
    train = g.subject % 5 != 0  # unseen subjects in the test part
    acc = _lda_accuracy(x, g.emotion, train)
    assert 0.6 < acc < 0.95, acc  # far above chance (0.25) but not trivially separable
    low = generate_gaits(2400, 21, frames=2, style_noise=0.3)
    xl = np.stack([low.style[k] for k in STYLE_NAMES], 1).astype(np.float64)
    assert _lda_accuracy(xl, low.emotion, train) > max(0.97, acc)


def test_large_batch_generates():
    g = generate_gaits(10_000, 0, frames=75)  # vectorised: a couple of seconds, no timing assertion
    assert g.gaits.shape == (10_000, 75, 16, 3) and np.isfinite(g.gaits).all()
    assert list(np.bincount(g.emotion)) == [2500] * 4


@pytest.mark.parametrize("kwargs, match", [
    (dict(n=0), "n must"), (dict(n=5, frames=1), "frames"), (dict(n=5, mode="orbit"), "mode"),
    (dict(n=3, emotions=[0, 1, 4]), "emotion labels"), (dict(n=3, emotions=[0, -1, 2]), "emotion labels"),
    (dict(n=3, emotions=[0, 1]), "shape"), (dict(n=2, emotions=[0.5, 1.0]), "integer"),
    (dict(n=2, style_noise=-1.0), "style_noise"), (dict(n=2, gaits_per_subject=0), "gaits_per_subject"),
    (dict(n=2, fps=0.0), "fps"),
])
def test_generate_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        generate_gaits(**kwargs)


def test_records_wrapper():
    r = synthetic_emotion_records(24, 7, frames=30, gaits_per_subject=4)
    g = generate_gaits(24, 7, frames=30)
    assert isinstance(r, ReadResult) and r.skipped == [] and len(r.records) == 24
    rec = r.records[5]
    assert isinstance(rec, GaitRecord)
    assert rec.key == f"synthetic_00005_{sk.EMOTIONS[g.emotion[5]]}" and rec.sequence == rec.key
    assert rec.emotion == g.emotion[5] and rec.subject == f"s{g.subject[5]:04d}"
    assert rec.source == "synthetic" and rec.mask is None and rec.fps == 30.0
    np.testing.assert_array_equal(rec.gait, g.gaits[5])
    assert len({x.key for x in r.records}) == 24
    assert all(x.num_frames == 30 and x.gait.dtype == np.float32 for x in r.records)


def test_records_variable_lengths():
    r = synthetic_emotion_records(60, 2, frames=75, min_frames=26, mode="walk")
    g = generate_gaits(60, 2, frames=75, mode="walk")
    lengths = np.array([x.num_frames for x in r.records])
    assert lengths.min() >= 26 and lengths.max() <= 75 and len(set(lengths)) > 10
    for x, full in zip(r.records[:10], g.gaits[:10]):
        s = x.meta["start_frame"]
        np.testing.assert_array_equal(x.gait, full[s:s + x.num_frames])  # a window of the same walk
    again = synthetic_emotion_records(60, 2, frames=75, min_frames=26, mode="walk")
    assert [x.num_frames for x in again.records] == list(lengths)


@pytest.mark.parametrize("kwargs", [dict(min_frames=0), dict(min_frames=80), dict(n=0), dict(mode="x"),
                                    dict(frames=1, min_frames=1)])
def test_records_reject_bad_arguments(kwargs):
    with pytest.raises(ValueError):
        synthetic_emotion_records(**{"n": 4, **kwargs})
