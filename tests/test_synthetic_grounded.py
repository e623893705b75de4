"""The grounded style table and the capture randomisation of the synthetic walkers (issue 9).

Figures held here are those the module docstring cites (``ewarenet/data/synthetic.py``, "Grounded
style"); the capture knobs are ``ewarenet/data/capture.py``'s.
"""
import hashlib

import hydra
import numpy as np
import pytest

from ewarenet.data import capture
from ewarenet.data import skeleton as sk
from ewarenet.data.synthetic import (GROUNDED_TABLE, STYLE_NAMES, STYLE_TABLE, generate_gaits,
                                synthetic_emotion_records)

HAPPY, SAD, ANGRY, NEUTRAL = (sk.EMOTIONS.index(e) for e in ("happy", "sad", "angry", "neutral"))
# Only the fps clock changes: no heading, turn, pace change, pitch, noise, dropouts or placement.
CLOCK_ONLY = dict(systems={"mocap": 1.0}, heading=0.0, turn_rate=0.0, speed_change=0.0, noise=0.0,
                  dropout=0.0, proportions=0.0)


def _digest(g) -> str:
    m = hashlib.sha256()
    for a in [g.gaits, g.emotion, g.subject, g.heading] + [g.style[k] for k in sorted(g.style)]:
        m.update(np.ascontiguousarray(a).tobytes())
    return m.hexdigest()


# sha256 of generate_gaits' arrays computed on main at 2f16487 (before style / capture existed)
BEFORE = {
    "cycle": ("ef651d7f7944ccccb0ee2218c176d19de2799727bb4738aa04bc8a5514ee9816", dict(n=64, seed=3, frames=75)),
    "walk": ("a179d1bae42c56949c99d4d3b02c1f2839b05757f49b244ff68eb3d5e11da748",
             dict(n=32, seed=5, frames=150, mode="walk")),
    "walk_future": ("c210f6609b1252e09847183814671210d8ab470ae6b0bb152909b5f1705b0fac",
                    dict(n=32, seed=5, frames=150, mode="walk", emotion_future=1.0)),
}


@pytest.mark.parametrize("case", sorted(BEFORE))
def test_default_walkers_are_bit_identical_to_before(case):
    digest, kwargs = BEFORE[case]
    assert _digest(generate_gaits(**kwargs)) == digest
    assert _digest(generate_gaits(**kwargs, style="default", capture=None)) == digest
    assert generate_gaits(**kwargs).mask is None


@pytest.fixture(scope="module")
def grounded():
    return generate_gaits(4000, 21, frames=2, style="grounded")   # styles only: frames barely matter


def test_grounded_neutral_walkers_match_the_reported_figures(grounded):
    s, e = grounded.style, grounded.emotion == NEUTRAL
    # laboratory walking, 16 people: 1.26 +- 0.07 m/s, 117 +- 4 steps/min, stride 1.33 +- 0.05 m
    # (means +- standard errors; the sds are 4 x those)
    speed, cadence, stride = s["speed"][e], 60.0 * s["cadence"][e], s["stride_length"][e]
    assert abs(speed.mean() - 1.26) < 2 * 0.07 and abs(cadence.mean() - 117) < 2 * 4
    assert abs(stride.mean() - 1.33) < 2 * 0.05
    assert 0.8 * 0.28 < speed.std() < 1.2 * 0.28 and 0.8 * 16 < cadence.std() < 1.2 * 16
    assert 0.8 * 0.20 < stride.std() < 1.2 * 0.20


def test_grounded_emotions_differ_in_the_reported_directions(grounded):
    s, e = grounded.style, grounded.emotion

    def m(k):
        return [float(np.mean(s[k][e == c])) for c in range(4)]

    speed, cadence, stride, arms = m("speed"), m("cadence"), m("stride_length"), m("arm_swing")
    assert speed[SAD] < speed[NEUTRAL] < min(speed[HAPPY], speed[ANGRY])          # Gross 2012, Homagain 2023
    assert cadence[SAD] < cadence[NEUTRAL] and cadence[ANGRY] > cadence[HAPPY]    # Alvarez 2025, Halovic 2018
    assert stride[SAD] < stride[NEUTRAL] < min(stride[HAPPY], stride[ANGRY])      # Halovic & Kroos 2018
    assert arms[SAD] < arms[NEUTRAL] < min(arms[HAPPY], arms[ANGRY])              # Michalak 2009, Halovic
    for k in ("head_pitch", "trunk_lean", "shoulder_hunch"):                      # Gross 2012, Michalak
        assert m(k)[SAD] == max(m(k)), k
    assert m("trunk_lean")[HAPPY] == min(m("trunk_lean"))                         # joy: trunk extension
    assert m("bounce")[SAD] < m("bounce")[NEUTRAL] < m("bounce")[HAPPY]           # Michalak; Halovic
    assert m("elbow_flex")[ANGRY] == max(m("elbow_flex"))                         # Roether 2009


def test_grounded_style_shows_in_the_joints():
    g = generate_gaits(400, 4, frames=150, style="grounded")
    ahead = g.gaits[:, :, 15, 2].astype(np.float64) - g.gaits[:, :, 12, 2]   # left foot ahead (-z)
    steps = (np.diff(np.sign(ahead), axis=1) != 0).sum(1)
    np.testing.assert_allclose(steps, g.style["cadence"] * 149 / g.fps, atol=1.5)
    head = g.gaits[:, :, 3] - g.gaits[:, :, 2]
    flexion = np.degrees(np.arctan2(-head[..., 2], head[..., 1])).mean(1)
    assert np.median(flexion[g.emotion == SAD]) > np.median(flexion[g.emotion == NEUTRAL]) + 8


def test_style_tables_share_their_parameters_and_bad_style_is_refused():
    assert list(GROUNDED_TABLE) == list(STYLE_TABLE)
    with pytest.raises(ValueError, match="style must be one of"):
        generate_gaits(4, style="measured")


# ---------------------------------------------------------------- capture randomisation

@pytest.fixture(scope="module")
def varied():
    return generate_gaits(240, 7, frames=75, style="grounded", capture="varied")


def _legs(gaits):
    bones = np.linalg.norm(gaits[:, :, 1:] - gaits[:, :, sk.PARENTS[1:]], axis=-1).mean(1)
    return bones[:, [10, 11]].sum(1)


def test_capture_is_seeded_and_leaves_the_walkers_alone(varied):
    again = generate_gaits(240, 7, frames=75, style="grounded", capture="varied")
    np.testing.assert_array_equal(varied.gaits, again.gaits)
    np.testing.assert_array_equal(varied.mask, again.mask)
    other = generate_gaits(240, 8, frames=75, style="grounded", capture="varied")
    assert not np.allclose(varied.gaits, other.gaits)
    plain = generate_gaits(240, 7, frames=75, style="grounded")
    for k in (*STYLE_NAMES, "stride_length", "phase"):   # the capture has its own stream: same styles
        np.testing.assert_array_equal(plain.style[k], varied.style[k])
    assert not np.allclose(plain.style["height"], varied.style["height"])      # but wider bodies
    assert not np.allclose(plain.gaits, varied.gaits)


def test_capture_varies_systems_scale_and_bodies(varied):
    assert (varied.gaits[:, :, 0] == 0).all()                   # root-centred, like EWalk
    systems = varied.capture["system"]
    assert set(systems) == set(capture.SYSTEMS)
    legs = _legs(varied.gaits.astype(np.float64))
    assert legs.min() < 0.65 and legs.max() > 0.9 and legs.std() > 0.06   # EWalk's 0.706 inside
    # the EWalk-like captures sit on EWalk's own bones (times their scale)
    ew = systems == "ewalk"
    bones = np.linalg.norm(varied.gaits[ew][:, :, 1:] - varied.gaits[ew][:, :, sk.PARENTS[1:]], axis=-1)
    ratio = np.median(bones, 1) / np.array(capture.EWALK_BONES)
    np.testing.assert_allclose(ratio, np.repeat(varied.capture["scale"][ew][:, None], 15, 1), rtol=0.03)
    assert set(np.unique(varied.capture["fps_capture"])) >= {25.0, 30.0, 60.0, 120.0}


def test_the_capture_clock_changes_the_apparent_cadence():
    g = generate_gaits(160, 2, frames=150, style="grounded", capture={**CLOCK_ONLY, "fps_error": 0.2})
    ahead = g.gaits[:, :, 15, 2].astype(np.float64) - g.gaits[:, :, 12, 2]
    steps = (np.diff(np.sign(ahead), axis=1) != 0).sum(1)
    expected = g.style["cadence"] * 149 / g.fps * (1.0 + g.capture["fps_error"])
    np.testing.assert_allclose(steps, expected, atol=1.5)
    assert np.ptp(g.capture["fps_error"]) > 0.3


def test_tracking_noise_scales_with_the_knob():
    def bone_cv(noise):
        g = generate_gaits(60, 3, frames=75, capture={**CLOCK_ONLY, "noise": noise})
        bones = np.linalg.norm(g.gaits[:, :, 1:] - g.gaits[:, :, sk.PARENTS[1:]], axis=-1).astype(np.float64)
        return np.median(bones.std(1) / bones.mean(1))
    quiet, noisy = bone_cv(0.0), bone_cv(4.0)
    assert quiet < 1e-3                          # a retargeted skeleton is exact but for resampling
    assert 0.005 < noisy < 0.1                   # 2-12 mm of noise on bones of about 0.2-0.45 m


def test_dropped_joints_are_filled_and_masked_without_touching_the_rest():
    knobs = dict(systems={"kinect": 1.0}, dropout=3.0)
    g = generate_gaits(40, 5, frames=75, capture=knobs)
    kept = generate_gaits(40, 5, frames=75, capture={**knobs, "dropout": 0.0})
    assert kept.mask.all() and g.mask[:, :, 0].all()
    assert 0.01 < 1.0 - g.mask.mean() < 0.3 and np.isfinite(g.gaits).all()
    # dropouts are drawn after the noise: tracked frames are exactly the undropped capture's
    both = np.broadcast_to(g.mask[..., None], g.gaits.shape)
    np.testing.assert_array_equal(g.gaits[both], kept.gaits[both])
    gap = np.abs(g.gaits - kept.gaits)[~both]
    assert 0 < np.median(gap) < 0.1                        # filled in, not zeros nor copies


def test_heading_and_turns_follow_their_draws():
    g = generate_gaits(60, 6, frames=75, capture={**CLOCK_ONLY, "heading": 30.0, "turn_rate": 20.0})
    hips = g.gaits[:, :, 13].astype(np.float64) - g.gaits[:, :, 10]      # left -> right hip, +x at 0
    yaw = np.degrees(np.arctan2(-hips[..., 2], hips[..., 0]))
    t = np.arange(75) / 30.0
    expected = g.capture["heading"][:, None] + g.capture["turn_rate"][:, None] * (t - t[-1] / 2)
    residual = yaw - expected
    assert np.abs(np.median(residual, 1)).max() < 6       # the pelvis' own yaw swings +- a few deg
    assert np.ptp(g.capture["heading"]) > 30


def test_capture_knobs_are_checked():
    with pytest.raises(ValueError, match="unknown knob 'fps'"):
        generate_gaits(4, capture={"fps": 25})
    with pytest.raises(ValueError, match="unknown system 'vicon'"):
        generate_gaits(4, capture={"systems": {"vicon": 1.0}})
    with pytest.raises(ValueError, match="noise"):
        generate_gaits(4, capture={"noise": -1.0})
    with pytest.raises(ValueError, match="mode='cycle'"):
        generate_gaits(4, mode="walk", capture="varied")
    with pytest.raises(ValueError, match="capture must be"):
        generate_gaits(4, capture="noisy")


def test_records_carry_masks_and_capture_parameters():
    r = synthetic_emotion_records(24, 1, min_frames=18, style="grounded", capture="varied")
    lengths = [rec.num_frames for rec in r.records]
    assert min(lengths) >= 18 and max(lengths) <= 75
    for rec in r.records:
        assert rec.mask.shape == rec.gait.shape[:2] and rec.meta["capture"]["system"] in capture.SYSTEMS
    assert set(r.records[0].meta["style"]) >= set(STYLE_TABLE)


def test_the_varied_data_config_sets_up(train_cfg):
    cfg = train_cfg(["data@ecn.data=synthetic_varied", "ecn.data.source.n=48"])
    assert cfg.ecn.data.source.style == "grounded" and cfg.ecn.data.source.capture == "varied"
    dm = hydra.utils.instantiate(cfg.ecn.data)
    dm.setup()
    assert dm.name == "synthetic_varied" and sum(dm.report["gaits_per_split"].values()) == 48
    assert dm._data["train"][0]["gait"].shape == (75, 16, 3)   # 18-75 frames, looped like EWalk's


def test_separability_ceiling_takes_the_varied_data():
    import importlib.util

    from tests.conftest import ROOT

    spec = importlib.util.spec_from_file_location("separability_ceiling", ROOT / "scripts" / "separability_ceiling.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    (run,) = module.main(["--data", "synthetic_varied", "ecn.data.source.n=120", "seed=1"])
    assert run["data"] == "synthetic_varied" and run["split_by"] == "subject" and 0.5 < run["accuracy"] <= 1.0


def test_varied_walkers_cover_the_real_ewalk_gaits(shared_data):
    """Each simple statistic of the EWalk sample gaits lies inside the varied walkers' range (STEP's
    CVAE gaits are left out: their legs and shoulders are collapsed, see ../shared/data/README.md)."""
    from ewarenet.data.formats.ewalk_h5 import read_ewalk_dir

    real = read_ewalk_dir(shared_data / "ewalk", label_map=["happy", "angry", "sad", "neutral"]).records
    ours = synthetic_emotion_records(300, 0, min_frames=18, style="grounded", capture="varied").records
    plain = synthetic_emotion_records(300, 0).records
    def stats(recs):
        return {k: np.array([capture.gait_stats(r.gait)[k] for r in recs]) for k in capture.STAT_NAMES}

    a, b, c = stats(real), stats(ours), stats(plain)
    covers = lambda s, k: s[k].min() <= a[k].min() and a[k].max() <= s[k].max()  # noqa: E731
    for k in ("frames", "height", "leg", "spread", "spread_rel", "arm_swing_rel", "step_range_rel", "bone_cv",
              "trunk_angle", "head_angle", "shoulder_drop"):
        assert covers(b, k), k
    for k in ("frames", "bone_cv", "shoulder_drop"):    # where the plain walkers miss EWalk
        assert not covers(c, k), k
