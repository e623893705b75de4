"""The consumer contract (ewarenet.contract): layouts and their maps onto canonical-16, resampling,
the manifest schema, and that importing it pulls in neither torch nor the training package."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ewarenet import contract
from ewarenet.data import skeleton
from ewarenet.contract import LAYOUTS, First, Layout, Mean, to_canonical, validate_manifest
from tests import skeleton_reference as ref

ROOT = Path(__file__).resolve().parents[1]


# --- layouts ----------------------------------------------------------------------------------
def test_layouts_name_the_joints_the_spec_names():
    """Names, parents and picks against ``tests/skeleton_reference.py`` (written from the spec)."""
    assert contract.CANONICAL_JOINTS == ref.CANONICAL and contract.CANONICAL_PARENTS == ref.CANONICAL_PARENTS
    assert LAYOUTS["ntu25"].joints == ref.NTU25 and LAYOUTS["coco17"].joints == ref.COCO17
    ntu = LAYOUTS["ntu25"]
    assert tuple(ntu.index[ntu.to_canonical[j]] for j in contract.CANONICAL_JOINTS) == ref.NTU_PICK
    assert {n: lay.num_joints for n, lay in LAYOUTS.items()} == {"canonical16": 16, "ntu25": 25, "coco17": 17,
                                                                 "mediapipe33": 33}
    assert [lay.centre for lay in LAYOUTS.values()] == ["root", "SpineBase", "nose", "nose"]
    mp = LAYOUTS["mediapipe33"].index       # BlazePose's landmark numbers
    assert (mp["nose"], mp["left_eye_inner"], mp["mouth_right"], mp["left_shoulder"], mp["right_wrist"],
            mp["left_hip"], mp["right_ankle"], mp["right_foot_index"]) == (0, 1, 10, 11, 16, 23, 28, 32)


def test_every_layout_is_a_tree():
    for lay in LAYOUTS.values():
        for j in range(lay.num_joints):     # walking up from every joint reaches the centre
            seen = set()
            while lay.parents[j] >= 0:
                assert j not in seen, (lay.name, lay.joints[j])
                seen.add(j)
                j = lay.parents[j]
            assert lay.joints[j] == lay.centre


def _random(rng, shape, n_joints, c, p_seen=0.6, nan=True):
    pts = rng.normal(size=shape + (n_joints, c)).astype(np.float32) * 3
    seen = rng.random(shape + (n_joints,)) < p_seen
    if nan:                                  # whatever sits in unobserved joints must not leak
        pts[~seen] = np.nan
    return pts, seen


def test_coco17_gives_the_spec_s_canonical_joints():
    g, m = to_canonical(ref.COCO_KEYPOINTS, ref.COCO_VISIBLE, "coco17")
    np.testing.assert_array_equal(m, ref.COCO_EXPECTED_MASK)
    np.testing.assert_array_equal(g, ref.COCO_EXPECTED)      # hidden keypoints are NaN: none leaks
    assert g.dtype == np.float32
    for k in range(len(g)):                                  # a frame alone, and one more leading axis
        np.testing.assert_array_equal(to_canonical(ref.COCO_KEYPOINTS[k], ref.COCO_VISIBLE[k], "coco17")[0],
                                      ref.COCO_EXPECTED[k])
    g, m = to_canonical(ref.COCO_KEYPOINTS[None], ref.COCO_VISIBLE[None], "coco17")
    np.testing.assert_array_equal(g[0], ref.COCO_EXPECTED)
    kp, vis, head = ref.COCO_HEAD_BOTTOM_ONLY
    g, m = to_canonical(kp, vis, "coco17")
    assert m[3] and (g[3] == head).all()


def test_ntu25_gives_the_spec_s_canonical_joints():
    g, m = to_canonical(ref.NTU_JOINTS, ref.NTU_STATE, "ntu25", fill=None)   # state 0 = not tracked
    np.testing.assert_array_equal(g, ref.NTU_EXPECTED)
    np.testing.assert_array_equal(m, ref.NTU_EXPECTED_MASK)
    g, m = to_canonical(ref.NTU_JOINTS, ref.NTU_STATE, "ntu25")              # the default fills them with 0
    np.testing.assert_array_equal(g, np.where(ref.NTU_EXPECTED_MASK[:, None], ref.NTU_EXPECTED, 0))
    frames = np.stack([ref.NTU_JOINTS, 2 * ref.NTU_JOINTS])                   # a leading axis; the map is linear
    g, m = to_canonical(frames, None, "ntu25")
    assert m.shape == (2, 16) and m.all()
    np.testing.assert_array_equal(g, np.stack([ref.NTU_EXPECTED, 2 * ref.NTU_EXPECTED]))
    # a pick-only table is gathered in one go; the same table as rules (First of one name) is not
    ntu = LAYOUTS["ntu25"]
    assert ntu.picks == ref.NTU_PICK and LAYOUTS["coco17"].picks is None
    as_rules = Layout("ntu25_rules", ntu.joints, ntu.parents, {j: First(r) for j, r in ntu.to_canonical.items()})
    assert as_rules.picks is None
    g, m = to_canonical(ref.NTU_JOINTS, ref.NTU_STATE, as_rules, fill=None)
    np.testing.assert_array_equal(g, ref.NTU_EXPECTED)
    np.testing.assert_array_equal(m, ref.NTU_EXPECTED_MASK)


def test_mediapipe33_derives_the_trunk_and_head_by_name():
    lay = LAYOUTS["mediapipe33"]
    rng = np.random.default_rng(0)
    pts = rng.normal(size=(33, 3)).astype(np.float32)
    J, P = skeleton.JOINT_INDEX, lay.index

    def at(*names):
        return np.mean([pts[P[n]] for n in names], 0)

    g, m = to_canonical(pts, None, "mediapipe33")
    assert m.all()
    np.testing.assert_allclose(g[J["root"]], at("left_hip", "right_hip"), rtol=1e-6)
    np.testing.assert_allclose(g[J["neck"]], at("left_shoulder", "right_shoulder"), rtol=1e-6)
    np.testing.assert_allclose(g[J["spine"]], (g[J["root"]] + g[J["neck"]]) / 2, rtol=1e-6)
    np.testing.assert_allclose(g[J["head"]], at("left_ear", "right_ear"), rtol=1e-6)
    assert (g[J["left_hand"]] == pts[P["left_wrist"]]).all() and (g[J["right_foot"]] == pts[P["right_ankle"]]).all()
    seen = np.ones(33, bool)
    seen[P["left_ear"]] = False                    # an ear hidden: the eyes' centre stands in
    g, m = to_canonical(pts, seen, "mediapipe33")
    np.testing.assert_allclose(g[J["head"]], at("left_eye", "right_eye"), rtol=1e-6)
    seen[[P["left_eye"], P["right_hip"]]] = False  # and an eye: the nose; a hip hidden: no root, no spine
    g, m = to_canonical(pts, seen, "mediapipe33")
    assert (g[J["head"]] == pts[P["nose"]]).all() and m[J["head"]]
    assert not m[J["root"]] and not m[J["spine"]] and m[J["neck"]] and (g[J["root"]] == 0).all()
    seen[P["nose"]] = False
    assert not to_canonical(pts, seen, "mediapipe33")[1][J["head"]]


def test_canonical16_is_the_identity_and_bad_input_is_named():
    rng = np.random.default_rng(1)
    g, m = _random(rng, (10,), 16, 3, nan=False)
    out, mm = to_canonical(g, m, "canonical16", fill=None)
    np.testing.assert_array_equal(out, g)
    np.testing.assert_array_equal(mm, m)
    with pytest.raises(ValueError, match="layout coco17 has 17 joints.*got shape \\(10, 16, 3\\)"):
        to_canonical(g, m, "coco17")
    with pytest.raises(ValueError, match="mask must have shape \\(10, 16\\)"):
        to_canonical(g, m[:, :5], "canonical16")
    with pytest.raises(ValueError, match="unknown skeleton layout 'openpose'.*mediapipe33"):
        to_canonical(g, m, "openpose")


def test_a_table_naming_an_unknown_joint_fails_at_definition():
    table = {**LAYOUTS["coco17"].to_canonical, "head": First(Mean("head_bottom", "head_tip"), "nose")}
    with pytest.raises(ValueError, match="layout mine: .*unknown joints \\['head_tip'\\]"):
        Layout("mine", LAYOUTS["coco17"].joints, LAYOUTS["coco17"].parents, table)
    table = {k: v for k, v in LAYOUTS["coco17"].to_canonical.items() if k != "spine"}
    with pytest.raises(ValueError, match="without a rule \\['spine'\\]"):
        Layout("mine", LAYOUTS["coco17"].joints, LAYOUTS["coco17"].parents, table)


# --- resampling -------------------------------------------------------------------------------
@pytest.mark.parametrize("fps_in,fps_out", [(25.0, 30.0), (30.0, 25.0), (60.0, 30.0), (30.0, 30.0), (10.0, 30.0),
                                            (29.97, 30.0), (50.0, 12.5), (120.0, 7.0)])
def test_resample_matches_the_training_windows(fps_in, fps_out):
    from ewarenet.training.datamodules import forecast

    # training windows and consumers resample with one function
    assert forecast.resample is contract.resample
    rng = np.random.default_rng(int(fps_in * 10 + fps_out))
    for t in (1, 2, 37, 200):
        g, m = _random(rng, (t,), 16, 3, p_seen=0.8, nan=False)
        got, seen = contract.resample(g, m, fps_in, fps_out)
        # an independent reference: np.interp on each coordinate over the source's time stamps
        src_t = np.arange(t) / fps_in
        n = len(got)
        assert n == (1 if t == 1 else int(np.floor((t - 1) / fps_in * fps_out + 1e-9)) + 1)
        dst_t = np.arange(n) / fps_out
        want = np.stack([np.stack([np.interp(dst_t, src_t, g[:, j, c]) for c in range(3)], -1)
                         for j in range(16)], 1) if t > 1 else g
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-5)
        assert got.dtype == np.float32 and seen.dtype == bool
        # float64 stays float64 (the artifacts' float64 path for world coordinates far from the origin)
        far = g.astype(np.float64) + 1e6
        got64 = contract.resample(far, m, fps_in, fps_out)[0]
        assert got64.dtype == np.float64
        np.testing.assert_allclose(got64 - 1e6, got, rtol=0, atol=1e-5)
        # observed only where every source frame it is interpolated from is observed
        pos = dst_t * fps_in
        lo, hi = np.floor(pos + 1e-9).astype(int), np.ceil(pos - 1e-9).astype(int)
        lo, hi = np.minimum(lo, t - 1), np.minimum(hi, t - 1)
        np.testing.assert_array_equal(seen, m[lo] & m[hi])
        assert contract.resample(g, None, fps_in, fps_out)[1].all()
    batch, bm = _random(rng, (3, 50), 16, 2, p_seen=0.8, nan=False)   # leading batch axes, one by one
    got_g, got_m = contract.resample(batch, bm, fps_in, fps_out)
    for i in range(3):
        want_g, want_m = contract.resample(batch[i], bm[i], fps_in, fps_out)
        np.testing.assert_array_equal(got_g[i], want_g)
        np.testing.assert_array_equal(got_m[i], want_m)


def test_resample_masks_and_bad_rates():
    g = np.arange(3, dtype=np.float32).reshape(3, 1, 1) * np.ones((3, 2, 1), np.float32)
    m = np.array([[True, True], [False, True], [True, True]])
    out, mm = contract.resample(g, m, 10.0, 20.0)             # frames at 0, .5, 1, 1.5, 2 source frames
    np.testing.assert_allclose(out[:, 0, 0], [0, 0.5, 1, 1.5, 2])
    assert mm[:, 0].tolist() == [True, False, False, False, True] and mm[:, 1].all()
    for bad in (0, -30.0, float("nan")):
        with pytest.raises(ValueError, match="dst_fps must be a positive frame rate"):
            contract.resample(g, m, 10.0, bad)
    with pytest.raises(ValueError, match="mask must have shape \\(3, 2\\)"):
        contract.resample(g, m[:, :1], 10.0, 20.0)


# --- the manifest -----------------------------------------------------------------------------
def _stats(c):
    rows = [[0.1 * j] * c for j in range(16)]
    return {"position_mean": rows, "position_std": rows, "velocity_std": rows, "computed_on": "a test"}


EXTRA = {"config_hash": "abc123", "seed": 3, "source_checkpoint": "checkpoints/best.ckpt", "trained_on": "synthetic"}


def real_manifests() -> dict:
    """Manifests as the export functions write them today, through JSON (what a consumer reads)."""
    from ewarenet.export.manifests import emotion_manifest, intent_manifest
    from ewarenet.models.ecn import ECNConfig, EmotionNet

    out = {}
    for c in (3, 2):
        net = EmotionNet(ECNConfig(image_size=[32, 32], channels=[4, 8, 4], padding=1, head="pooled", in_channels=c))
        for fps in (30.0, None):
            out[f"ecn C={c} fps={fps}"] = emotion_manifest(net, fps=fps, extra=EXTRA)
        for name in ("forecaster", "intent"):
            for coords in ("global", "last_frame", "root_relative"):
                for has_ecn in (True, False):
                    out[f"{name} C={c} {coords} ecn={has_ecn}"] = intent_manifest(
                        name=name, obs_frames=8, pred_frames=4, channels=c, fps=25.0, coords=coords,
                        stats=_stats(c), has_ecn=has_ecn, resolution=0.0035, extra={"model": {"name": "transformer"}, **EXTRA})
    return {k: json.loads(json.dumps(m)) for k, m in out.items()}


def test_todays_manifests_validate():
    assert contract.MANIFEST_FORMAT == 1       # export.py writes the contract's format (one definition)
    for name, m in real_manifests().items():
        assert m["manifest_format"] == contract.MANIFEST_FORMAT
        assert validate_manifest(m, name) is m
        assert set(contract.SCHEMA[m["artifact"]]) <= set(m)


def test_every_missing_or_mistyped_key_is_named_with_the_file():
    for m in (real_manifests()["ecn C=3 fps=30.0"], real_manifests()["intent C=2 last_frame ecn=True"]):
        for key, types in contract.SCHEMA[m["artifact"]].items():
            broken = {k: v for k, v in m.items() if k != key}
            with pytest.raises(ValueError, match=f"run/export/x.pt: manifest has no key '{key}'"):
                validate_manifest(broken, "run/export/x.pt")
            wrong = {**m, key: 7 if types is str else "7"}
            with pytest.raises(ValueError, match=f"x.pt: manifest key '{key}' must be"):
                validate_manifest(wrong, "x.pt")


@pytest.mark.parametrize("key,value,message", [
    ("manifest_format", 2, "manifest_format 2 is newer than this reader knows \\(1\\); upgrade"),
    ("manifest_format", 0, "'manifest_format' must be 1 to 1"),
    ("manifest_format", True, "'manifest_format' must be int, got bool"),
    ("seed", True, "'seed' must be int, got bool"),
    ("artifact", "policy", "'artifact' must be one of ecn, forecaster, intent"),
    ("coords", "pelvis", "'coords' must be one of global, last_frame, root_relative"),
    ("T_obs", 0, "'T_obs' must be at least 1 frame"),
    ("fps", None, "'fps' must be int or float, got NoneType"),
    ("fps", -25.0, "'fps' must be a positive, finite frame rate"),
    ("C", 4, "'C' must be 3 \\(x, y, z\\) or 2"),
    ("config_hash", 12, "'config_hash' must be str"),
    ("skeleton", {"joints": list(reversed(skeleton.JOINTS)), "parents": list(skeleton.PARENTS)},
     "'skeleton' must be the canonical 16 joints"),
    ("skeleton", {"joints": list(skeleton.JOINTS)}, "no key 'skeleton.parents'"),
    ("normalisation", {"position_mean": [[0.0] * 3] * 16, "position_std": [[1.0] * 2] * 16},
     "'normalisation.position_std' must be 16 rows of C = 3"),
    ("outputs", [], "'outputs' must list the outputs"),
    ("inputs", {"mask": {}}, "'inputs' must describe 'gaits'"),
])
def test_bad_values_are_named(key, value, message):
    m = {**real_manifests()["intent C=3 global ecn=True"], key: value}
    with pytest.raises(ValueError, match="intent.pt: .*" + message):
        validate_manifest(m, "intent.pt")


def test_index_parse_and_require():
    ms = real_manifests()
    index = {"ecn.pt": ms["ecn C=3 fps=30.0"], "intent.pt": ms["intent C=3 last_frame ecn=True"]}
    assert contract.validate_index(index) == index
    with pytest.raises(ValueError, match="manifest.json \\[ecn.onnx\\]: manifest key 'artifact' is 'intent'"):
        contract.validate_index({"ecn.onnx": index["intent.pt"]})
    with pytest.raises(ValueError, match="manifest.json \\[intent.pt\\]: manifest has no key 'T_obs'"):
        contract.validate_index({"intent.pt": {k: v for k, v in index["intent.pt"].items() if k != "T_obs"}})
    with pytest.raises(ValueError, match="a.pt: no manifest.json inside"):
        contract.parse_manifest("", "a.pt")
    with pytest.raises(ValueError, match="a.pt: manifest.json is not valid JSON"):
        contract.parse_manifest("{oops", "a.pt")
    m = index["intent.pt"]
    contract.require(m, "intent.pt", C=3, T_obs=8, fps=25.0)
    with pytest.raises(ValueError, match="intent.pt: the consumer needs T_obs = 30, the artifact has T_obs = 8"):
        contract.require(m, "intent.pt", C=3, T_obs=30)


# --- what importing the contract pulls in -----------------------------------------------------
FORBIDDEN = ("torch", "lightning", "pytorch_lightning", "hydra", "omegaconf", "torchmetrics", "onnxruntime", "cv2",
             "ewarenet.models", "ewarenet.training", "ewarenet.export", "ewarenet.data")        # the training side's rooms

USE_CONTRACT = r"""
import json, sys
import numpy as np
import ewarenet.contract as c
m = c.validate_manifest(json.load(open(sys.argv[1])), sys.argv[1])
for name, lay in c.LAYOUTS.items():
    g, mask = c.to_canonical(np.ones((12, lay.num_joints, 3)), np.ones((12, lay.num_joints), bool), name)
g, mask = c.resample(g, mask, 25.0, m["fps"] + 5)
print(json.dumps({"modules": sorted(sys.modules), "frames": len(g)}))
"""


def clean_run(script: str, *args, cwd: Path) -> dict:
    """Run ``script`` in a fresh interpreter with this checkout importable; its last line is JSON."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    res = subprocess.run([sys.executable, "-c", script, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                         env=env, timeout=120)
    assert res.returncode == 0, res.stderr[-3000:]
    return json.loads(res.stdout.strip().splitlines()[-1])


def imported(modules: list[str], names=FORBIDDEN) -> list[str]:
    return sorted({n for n in names for k in modules if k == n or k.startswith(n + ".")})


def test_the_contract_imports_neither_torch_nor_the_training_package(tmp_path):
    path = tmp_path / "intent_manifest.json"
    path.write_text(json.dumps(real_manifests()["intent C=3 last_frame ecn=True"]))
    out = clean_run(USE_CONTRACT, path, cwd=tmp_path)
    assert out["frames"] == 14                              # 12 frames at 25 fps -> 30 fps
    assert imported(out["modules"]) == []
    ours = [k for k in out["modules"] if k.split(".")[0] == "ewarenet"]
    assert ours and all(k in ("ewarenet", "ewarenet.contract") or k.startswith("ewarenet.contract.") for k in ours)
    assert imported(["torch.nn", "ewarenet.training.tasks.forecast", "torchvision"]) == ["ewarenet.training", "torch"]
