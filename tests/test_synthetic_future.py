"""The ``emotion_future`` knob of the synthetic walkers: off = today's walkers, on = an
emotion-dependent change of motion that only the frames after it show."""
import numpy as np
import pytest
from hydra.utils import instantiate
from omegaconf import OmegaConf

from ewarenet.data import skeleton as sk
from ewarenet.data.synthetic import FUTURE_RAMP, RECUR_GAP, RECUR_HOLD, generate_gaits, synthetic_emotion_records

HAPPY, SAD, ANGRY, NEUTRAL = (sk.EMOTIONS.index(e) for e in ("happy", "sad", "angry", "neutral"))
FPS, FRAMES = 30.0, 240  # 8 s walks: at least 1 s after every change has eased in


@pytest.fixture(scope="module")
def pair():
    """The same 400 walkers with the knob off and at the default strength."""
    return (generate_gaits(400, 5, frames=FRAMES, fps=FPS, mode="walk"),
            generate_gaits(400, 5, frames=FRAMES, fps=FPS, mode="walk", emotion_future=1.0))


def _speed(g, a, b):
    """Mean floor speed of the pelvis root over frames [a, b) per walker (a, b: (N,) ints)."""
    v = np.linalg.norm(np.diff(g.gaits[:, :, 0, [0, 2]], axis=1), axis=-1) * g.fps
    return np.array([v[i, a[i]:b[i]].mean() for i in range(len(v))])


def _turn_rate(g, factor):
    """Heading change (deg/s) between the last two strides, from the pelvis displacement over
    whole strides (so the pelvis sway cancels); and the stride length in frames. ``factor``: the
    speed (so cadence) factor in force at the end of the walk."""
    stride = np.round(2.0 / (g.style["cadence"] * factor) * g.fps).astype(int)
    r, end = g.gaits[:, :, 0, [0, 2]].astype(np.float64), g.gaits.shape[1] - 1
    idx = np.arange(len(r))
    d1, d2 = r[idx, end - stride] - r[idx, end - 2 * stride], r[:, end] - r[idx, end - stride]
    ang = np.degrees(np.arctan2(d2[:, 0], d2[:, 1]) - np.arctan2(d1[:, 0], d1[:, 1]))
    return ((ang + 180.0) % 360.0 - 180.0) / (stride / g.fps), stride


def _frames(g):
    frame = np.floor(g.future["time"] * g.fps).astype(int)
    return frame, frame + int(np.ceil(FUTURE_RAMP * g.fps)) + 1


def test_default_equals_knob_explicitly_zero():
    for mode in ("walk", "cycle"):
        a = generate_gaits(40, 3, frames=60, mode=mode)
        b = generate_gaits(40, 3, frames=60, mode=mode, emotion_future=0.0)
        assert a.gaits.tobytes() == b.gaits.tobytes() and a.future is None and b.future is None
        assert all(np.array_equal(a.style[k], b.style[k]) for k in a.style)
    ra = synthetic_emotion_records(20, 3, frames=60, mode="walk", min_frames=40)
    rb = synthetic_emotion_records(20, 3, frames=60, mode="walk", min_frames=40, emotion_future=0)
    for x, y in zip(ra.records, rb.records):
        assert x.gait.tobytes() == y.gait.tobytes() and x.meta == y.meta and "future" not in x.meta


def test_data_config_composes_unchanged_apart_from_the_knob(train_cfg):
    off_cfg = train_cfg(["data=synthetic_walks"], name="off")
    off = OmegaConf.to_container(off_cfg.data, resolve=True)
    on = OmegaConf.to_container(train_cfg(["data=synthetic_walks", "data.source.emotion_future=1.0"],
                                          name="on").data, resolve=True)
    assert off["source"].pop("emotion_future") == 0.0 and on["source"].pop("emotion_future") == 1.0
    assert on == off
    # the configured reader (knob at its default) gives exactly the call without the knob
    small = {"n": 12, "frames": 60}
    today = {k: v for k, v in off["source"].items() if not k.startswith("_")} | small
    configured = instantiate(off_cfg.data.source)(**small)
    for x, y in zip(synthetic_emotion_records(**today).records, configured.records, strict=True):
        assert x.gait.tobytes() == y.gait.tobytes() and x.meta == y.meta


def test_frames_before_the_change_are_unchanged(pair):
    off, on = pair
    first, _ = _frames(on)
    assert ((first > 0.2 * FRAMES - 2) & (first < 0.8 * FRAMES)).all()
    for i in range(len(first)):
        assert on.gaits[i, :first[i] + 1].tobytes() == off.gaits[i, :first[i] + 1].tobytes(), i
    changed = np.abs(on.gaits - off.gaits).max(axis=(1, 2, 3)) > 1e-3
    assert not changed[on.emotion == NEUTRAL].any()        # neutral walkers keep walking as they were
    assert changed[on.emotion != NEUTRAL].all()


def test_speed_change_after_the_event_by_emotion(pair):
    off, on = pair
    first, eased = _frames(on)
    end = np.full(len(first), FRAMES - 1)
    log_change = np.log(_speed(on, eased, end) / _speed(on, np.zeros_like(first), first))
    mean = [log_change[on.emotion == e].mean() for e in range(sk.NUM_EMOTIONS)]
    spread = [log_change[on.emotion == e].std() for e in range(sk.NUM_EMOTIONS)]
    assert mean[SAD] < np.log(0.75)                         # sad walkers slow down (to ~0.70)
    for e in (ANGRY, NEUTRAL):                               # angry and neutral keep their speed
        assert abs(mean[e]) < 0.02 and spread[e] < 0.03
    assert spread[HAPPY] > 0.1 and np.abs(log_change[on.emotion == HAPPY]).mean() > 0.08  # happy vary
    assert spread[HAPPY] > 3 * max(spread[e] for e in (SAD, ANGRY, NEUTRAL))
    baseline = np.log(_speed(off, eased, end) / _speed(off, np.zeros_like(first), first))
    assert abs(baseline[off.emotion == SAD].mean()) < 0.02  # the knob, not the walk, slows them


def test_heading_change_after_the_event_by_emotion(pair):
    off, on = pair
    rate_on, stride = _turn_rate(on, on.future["speed_factor"])
    rate_off, _ = _turn_rate(off, 1.0)
    _, eased = _frames(on)
    e = np.where(eased <= FRAMES - 1 - 2 * stride, on.emotion, -1)  # both strides after the change
    assert min(np.sum(e == k) for k in range(sk.NUM_EMOTIONS)) >= 25
    assert np.abs(rate_off[e == ANGRY]).mean() > 6.0        # they curved before ...
    assert np.abs(rate_on[e == ANGRY]).mean() < 1.0         # ... and go straight after the change
    assert np.abs(rate_on - rate_off)[e == HAPPY].mean() > 8.0   # happy walkers turn
    assert np.abs(rate_on[e == SAD]).mean() > 6.0          # sad walkers keep curving as before
    # (measured over their own, longer strides: a slightly different stretch of the same curve)
    assert np.abs(rate_on - rate_off)[e == SAD].mean() < 1.5


def test_knob_scales_the_strength_and_keeps_walkers_physical():
    half = generate_gaits(200, 5, frames=FRAMES, mode="walk", emotion_future=0.5)
    full = generate_gaits(200, 5, frames=FRAMES, mode="walk", emotion_future=1.0)
    np.testing.assert_array_equal(half.future["time"], full.future["time"])  # same seed, same times
    sad = half.emotion == SAD
    np.testing.assert_allclose(np.log(half.future["speed_factor"][sad]), 0.5 * np.log(0.7), rtol=1e-5)
    np.testing.assert_allclose(half.future["turn_rate"], 0.5 * full.future["turn_rate"], rtol=1e-5)
    again = generate_gaits(200, 5, frames=FRAMES, mode="walk", emotion_future=0.5)
    assert again.gaits.tobytes() == half.gaits.tobytes()
    feet = full.gaits[:, :, [12, 15], 1]
    assert feet.min() > -1e-4 and np.isfinite(full.gaits).all()
    bones = np.linalg.norm(full.gaits[:, :, 1:] - full.gaits[:, :, list(sk.PARENTS[1:])], axis=-1)
    assert (np.ptp(bones, axis=1) < 1e-4).all()              # bone lengths stay constant


def test_records_carry_the_change_relative_to_their_first_frame():
    whole = synthetic_emotion_records(20, 2, frames=150, mode="walk", emotion_future=1.0)
    crop = synthetic_emotion_records(20, 2, frames=150, mode="walk", emotion_future=1.0, min_frames=60)
    for a, b in zip(whole.records, crop.records):
        shift = b.meta["start_frame"] / 30.0
        assert b.meta["future"]["time"] == pytest.approx(a.meta["future"]["time"] - shift)


@pytest.mark.parametrize("kwargs, match", [
    ({"emotion_future": -0.5}, ">= 0"), ({"emotion_future": float("nan")}, ">= 0"),
    ({"emotion_future": True}, ">= 0"), ({"emotion_future": "1"}, ">= 0"),
    ({"emotion_future": 1.0, "mode": "cycle"}, "mode='walk'"),
])
def test_knob_rejects_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        generate_gaits(4, 0, **({"mode": "walk"} | kwargs))


# --- emotion_future_mode="recurring": an episode of the change every 1-2 s -----------------------

@pytest.fixture(scope="module")
def recurring():
    """The walkers of ``pair`` with recurring episodes at strength 2, and their 150-frame windows."""
    return generate_gaits(400, 5, frames=FRAMES, fps=FPS, mode="walk", emotion_future=2.0,
                          emotion_future_mode="recurring")


def _episodes(g):
    """(N, E) start and end (s) of each episode; inf where a slot is unused."""
    start = g.future["time"].astype(np.float64)
    return start, start + 2 * FUTURE_RAMP + RECUR_HOLD


def test_once_is_the_mode_of_the_first_check():
    a = generate_gaits(40, 3, frames=150, mode="walk", emotion_future=1.0)
    b = generate_gaits(40, 3, frames=150, mode="walk", emotion_future=1.0, emotion_future_mode="once")
    assert a.gaits.tobytes() == b.gaits.tobytes() and a.future["time"].shape == (40,)
    off = generate_gaits(40, 3, frames=150, mode="walk", emotion_future_mode="recurring")
    assert off.gaits.tobytes() == generate_gaits(40, 3, frames=150, mode="walk").gaits.tobytes()


def test_recurring_episodes_reach_the_future_of_most_windows(pair, recurring):
    """Windows of 30 observed + 30 future frames every 15 frames (conf/data/synthetic_walks.yaml): an
    episode starts inside the future of most of them, a single change inside the future of few."""
    start, end = _episodes(recurring)
    used = np.isfinite(start[:, 1:])                        # each later episode, after the one before
    assert (start[:, 1:][used] - start[:, :-1][used] >= RECUR_GAP[0] - 1e-5).all()
    assert (start[:, 0] < RECUR_GAP[1]).all() and (end[:, :-1] <= start[:, 1:] + 1e-5).all()   # no overlap
    starts = np.arange(0, FRAMES - 60 + 1, 15) / FPS
    fut_a, fut_b = starts + 30 / FPS, starts + 60 / FPS
    inside = lambda t: ((t[:, :, None] >= fut_a) & (t[:, :, None] < fut_b)).any(1)  # noqa: E731  (N, W)
    assert inside(start).mean() > 0.6
    once = pair[1].future["time"][:, None].astype(np.float64)
    assert inside(once).mean() < 0.2


def test_recurring_sad_walkers_slow_down_and_recover(pair, recurring):
    off, on = pair[0], recurring
    v_on = np.linalg.norm(np.diff(on.gaits[:, :, 0, [0, 2]], axis=1), axis=-1) * FPS
    v_off = np.linalg.norm(np.diff(off.gaits[:, :, 0, [0, 2]], axis=1), axis=-1) * FPS
    start, end = _episodes(on)
    peak, after = [], []
    for i in np.flatnonzero(on.emotion == SAD):
        for a, b in zip(start[i], end[i]):
            if b < (FRAMES - 20) / FPS:
                mid, fa, fb = int((a + b) / 2 * FPS), int(b * FPS) + 2, int(b * FPS) + 12
                peak.append(v_on[i, mid - 5:mid + 5].mean() / v_off[i, mid - 5:mid + 5].mean())
                nxt = start[i][start[i] > a].min(initial=np.inf)
                if nxt * FPS > fb:
                    after.append(v_on[i, fa:fb].mean() / v_off[i, fa:fb].mean())
    assert len(peak) > 100 and len(after) > 50
    assert abs(np.median(peak) - 0.7 ** 2) < 0.06          # strength 2: 0.49 x at an episode's peak
    assert abs(np.median(after) - 1.0) < 0.03              # ... and back to their own speed after it
    first = np.floor(start[:, 0] * FPS).astype(int)
    for i in range(len(first)):                            # frames before the first episode are today's
        assert on.gaits[i, :first[i] + 1].tobytes() == off.gaits[i, :first[i] + 1].tobytes(), i
    changed = np.abs(on.gaits - off.gaits).max(axis=(1, 2, 3)) > 1e-3
    assert not changed[on.emotion == NEUTRAL].any() and changed[on.emotion != NEUTRAL].all()


def test_recurring_walkers_stay_physical_and_records_list_their_episodes(recurring):
    feet = recurring.gaits[:, :, [12, 15], 1]
    assert feet.min() > -1e-4 and np.isfinite(recurring.gaits).all()
    bones = np.linalg.norm(recurring.gaits[:, :, 1:] - recurring.gaits[:, :, list(sk.PARENTS[1:])], axis=-1)
    assert (np.ptp(bones, axis=1) < 1e-4).all()
    whole = synthetic_emotion_records(20, 2, frames=150, mode="walk", emotion_future=1.0,
                                      emotion_future_mode="recurring")
    crop = synthetic_emotion_records(20, 2, frames=150, mode="walk", emotion_future=1.0,
                                     emotion_future_mode="recurring", min_frames=60)
    for a, b in zip(whole.records, crop.records):
        times = a.meta["future"]["time"]
        assert 2 <= len(times) <= 5 and len(a.meta["future"]["speed_factor"]) == len(times)
        shift = b.meta["start_frame"] / 30.0
        assert b.meta["future"]["time"] == pytest.approx([t - shift for t in times])


def test_mode_rejects_unknown_values():
    with pytest.raises(ValueError, match="emotion_future_mode must be one of"):
        generate_gaits(4, 0, mode="walk", emotion_future=1.0, emotion_future_mode="often")


def test_the_data_config_selects_recurring_episodes(train_cfg):
    cfg = train_cfg(["data=synthetic_walks", "data.source.emotion_future=2.0",
                     "data.source.emotion_future_mode=recurring"])        # as scripts/gate_check.py passes it
    records = instantiate(cfg.data.source)(n=8, frames=150).records
    assert all(isinstance(r.meta["future"]["time"], list) and len(r.meta["future"]["time"]) >= 2 for r in records)
