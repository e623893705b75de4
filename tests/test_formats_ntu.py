"""NTU RGB+D ``.skeleton`` reader: format-exact fixtures, the broken-file corpus, folders and cache."""
from __future__ import annotations

import logging
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from ewarenet.data.formats import folder, ntu
from ewarenet.data.formats.ntu import (
    NTU_TRAIN_CAMERAS,
    NTU_TRAIN_SUBJECTS,
    READER_VERSION,
    WALKING_ACTIONS,
    list_ntu_files,
    parse_ntu_name,
    parse_skeleton,
    read_missing_list,
    read_ntu_dir,
    read_ntu_file,
)
from ewarenet.data.records import DataError
from ewarenet.data.skeleton import NTU25_TO_CANONICAL

REAL = "ntu/S001C001P001R001A001.skeleton"
ID_A, ID_B, ID_C, ID_D = "72057594037931101", "72057594037931102", "72057594037931115", "72057594037931120"

# --- fixture writer: the exact on-disk layout --------------------------------------------------

# A standing person, SpineBase at the origin, y up, metres (Kinect v2 joint order).
TEMPLATE = np.array([
    (0.00, 0.00, 0.00), (0.00, 0.28, 0.01), (0.00, 0.52, 0.02), (0.00, 0.66, 0.02),      # spine, neck, head
    (-0.18, 0.45, 0.02), (-0.22, 0.20, 0.03), (-0.24, -0.02, 0.03), (-0.25, -0.08, 0.03),  # left arm
    (0.18, 0.45, 0.02), (0.22, 0.20, 0.03), (0.24, -0.02, 0.03), (0.25, -0.08, 0.03),      # right arm
    (-0.08, -0.02, 0.00), (-0.09, -0.42, 0.01), (-0.09, -0.80, 0.02), (-0.09, -0.85, -0.08),  # left leg
    (0.08, -0.02, 0.00), (0.09, -0.42, 0.01), (0.09, -0.80, 0.02), (0.09, -0.85, -0.08),   # right leg
    (0.00, 0.46, 0.02), (-0.25, -0.15, 0.03), (-0.22, -0.10, 0.04), (0.25, -0.15, 0.03), (0.22, -0.10, 0.04),
])


def walker(n: int, start, end, phase: float = 0.0) -> np.ndarray:
    """(n, 25, 3) camera-space joints of a person walking from ``start`` to ``end`` (root positions)."""
    t = np.arange(n)
    root = np.asarray(start, float) + (np.asarray(end, float) - start) * (t / max(n - 1, 1))[:, None]
    j = TEMPLATE[None] + root[:, None]
    swing = 0.12 * np.sin(2 * np.pi * t / 30 + phase)
    j[:, 13:16, 2] += swing[:, None]
    j[:, 17:20, 2] -= swing[:, None]
    j[:, 5:8, 2] -= 0.5 * swing[:, None]
    j[:, 9:12, 2] += 0.5 * swing[:, None]
    return j


def wide_ghost(n: int) -> np.ndarray:
    """A Kinect ghost: 25 joints strewn 1.5 m wide and 0.2 m tall (a table edge, a wall)."""
    x = np.linspace(-0.75, 0.75, 25)
    y = 0.1 * np.sin(np.arange(25))
    j = np.stack([x + 0.3, y - 0.4, np.full(25, 4.2)], -1)
    return np.repeat(j[None], n, 0) + 0.002 * np.arange(n)[:, None, None]


def fmt(v: float) -> str:
    return f"{v:.7g}"  # Kinect's writer: 7 significant digits, '0' for zero, no exponent in range


def body_lines(body_id: str, joints: np.ndarray, tracking=None) -> list[str]:
    tracking = np.full(25, 2) if tracking is None else np.asarray(tracking)
    out = [f"{body_id} 0 1 1 1 1 0 {fmt(0.02764709)} {fmt(0.05745083)} 2", "25"]
    for j, (x, y, z) in enumerate(joints):
        dx, dy = 256 + 365 * x / z, 212 - 365 * y / z
        cx, cy = 960 + 1060 * x / z, 540 - 1060 * y / z
        q = (0, 0, 0, 0) if j in (3, 15, 19, 21, 22, 23, 24) else (-0.2059419, 0.05349901, 0.9692109, -0.1239193)
        out.append(" ".join(fmt(v) for v in (x, y, z, dx, dy, cx, cy, *q)) + f" {int(tracking[j])}")
    return out


def skeleton_text(bodies_per_frame) -> str:
    """``bodies_per_frame``: per frame a list of ``(bodyID, joints (25, 3)[, tracking (25,)])``."""
    lines = [str(len(bodies_per_frame))]
    for bodies in bodies_per_frame:
        lines.append(str(len(bodies)))
        for b in bodies:
            lines += body_lines(*b)
    return "\n".join(lines) + "\n"


def write_skeleton(path: Path, bodies_per_frame) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(skeleton_text(bodies_per_frame))
    return path


def pair_walk(n: int = 20, seed: int = 0):
    """Two people walking towards each other (A059-like), slots swapped in every third frame."""
    a = walker(n, (-1.0, 0.0, 3.0), (1.0, 0.0, 3.0), phase=seed)
    b = walker(n, (1.0, 0.05, 3.6), (-1.0, 0.05, 3.6), phase=seed + 1.0)
    return [[(ID_B, b[t]), (ID_A, a[t])] if t % 3 == 0 else [(ID_A, a[t]), (ID_B, b[t])] for t in range(n)]


def single_walk(n: int = 10):
    a = walker(n, (-0.5, 0.0, 3.0), (0.5, 0.0, 3.2))
    return [[(ID_A, a[t])] for t in range(n)]


# --- constants, names ---------------------------------------------------------------------

def test_constants():
    assert NTU_TRAIN_SUBJECTS == (1, 2, 4, 5, 8, 9, 13, 14, 15, 16, 17, 18, 19, 25, 27, 28, 31, 34, 35, 38)
    assert NTU_TRAIN_CAMERAS == (2, 3) and WALKING_ACTIONS == (59, 60) and READER_VERSION == 1


def test_parse_ntu_name():
    want = {"setup": 17, "camera": 2, "performer": 8, "replication": 1, "action": 60}
    assert parse_ntu_name("/x/S017C002P008R001A060.skeleton") == want
    assert parse_ntu_name("S017C002P008R001A060") == want
    for bad in ("S17C002P008R001A060.skeleton", "S017C002P008R001A060.txt", "foo.skeleton"):
        with pytest.raises(DataError, match=re.escape(bad)):
            parse_ntu_name(bad)


def test_misnamed_file_is_a_data_error(tmp_path):
    f = write_skeleton(tmp_path / "walk01.skeleton", single_walk(12))
    with pytest.raises(DataError, match="walk01.skeleton.*not an NTU sample name"):
        read_ntu_file(f)


# --- the real sample ----------------------------------------------------------------------

def test_real_sample(shared_data):
    path = shared_data / REAL
    parsed = parse_skeleton(path)
    assert parsed["num_frames"] == 103 and list(parsed["bodies"]) == ["72057594037931101"]
    body = parsed["bodies"]["72057594037931101"]
    assert body["joints"].shape == (103, 25, 3) and body["joints"].dtype == np.float32
    # first joint line of the file, exactly as written
    assert body["joints"][0, 0].tolist() == pytest.approx([0.2181153, 0.1725972, 3.785547], abs=1e-7)

    res = read_ntu_file(path)
    assert len(res.records) == 1 and res.skipped == []
    r = res.records[0]
    assert r.gait.shape == (103, 16, 3) and r.gait.dtype == np.float32 and r.mask.shape == (103, 16)
    assert r.key == "S001C001P001R001A001_b72057594037931101"
    assert r.subject == "P001" and r.sequence == "S001C001P001R001A001" and r.emotion == -1 and r.fps == 30.0
    assert r.meta == {"setup": 1, "camera": 1, "performer": 1, "replication": 1, "action": 1,
                      "body_id": "72057594037931101", "first_frame": 0, "n_bodies_in_file": 1, "n_bodies_kept": 1}
    np.testing.assert_array_equal(r.gait[:, 0], body["joints"][:, 0])    # root = SpineBase
    np.testing.assert_array_equal(r.gait[:, 2], body["joints"][:, 20])   # neck = SpineShoulder
    np.testing.assert_array_equal(r.gait, body["joints"][:, list(NTU25_TO_CANONICAL)])
    np.testing.assert_array_equal(r.mask, body["tracking"][:, list(NTU25_TO_CANONICAL)] > 0)
    assert np.all((r.gait[..., 2] > 2.0) & (r.gait[..., 2] < 4.5))
    assert np.isfinite(r.gait).all()
    assert not np.allclose(r.gait[:, 0], 0)  # not root-centred


def test_real_sample_action_filter(shared_data, tmp_path):
    shutil.copy(shared_data / REAL, tmp_path)
    with pytest.raises(DataError, match=r"A059, A060.*found 1 \.skeleton files \(actions: A001 x1\)"):
        read_ntu_dir(tmp_path, progress=False)
    res = read_ntu_dir(tmp_path, actions=None, progress=False, workers=1)
    assert [r.key for r in res.records] == ["S001C001P001R001A001_b72057594037931101"]


# --- a generated two-person walk with Kinect ghosts -----------------------------------------

def ghost_walk(tmp_path: Path):
    n = 40
    a = walker(n, (-1.0, 0.0, 3.0), (1.0, 0.0, 3.0))
    b = walker(n, (1.0, 0.05, 3.6), (-1.0, 0.05, 3.6), phase=1.0)
    ghost = wide_ghost(n)
    ts_a = np.full((n, 25), 2)
    ts_a[5:10, 14] = 0   # AnkleLeft (canonical left foot) not tracked
    ts_a[3, 0] = 1       # SpineBase inferred: still observed
    ts_a[6, 7] = 0       # HandLeft is not a canonical joint
    frames = []
    for t in range(n):
        bodies = [(ID_A, a[t], ts_a[t])]
        if t not in (20, 21):                      # B leaves the view for two frames
            bodies.insert(0 if t % 3 == 0 else 1, (ID_B, b[t]))
        if 10 <= t < 15:
            bodies.insert(0, (ID_C, walker(1, (0, 0, 2.5), (0, 0, 2.5))[0]))  # a 5-frame flicker
        if 5 <= t < 25:
            bodies.insert(t % 2, (ID_D, ghost[t]))
        frames.append(bodies)
    return write_skeleton(tmp_path / "S001C001P003R002A059.skeleton", frames), a, b, ts_a


def test_multi_body_walk(tmp_path):
    path, a, b, ts_a = ghost_walk(tmp_path)
    res = read_ntu_file(path)
    stem = "S001C001P003R002A059"
    by_key = {r.key: r for r in res.records}
    assert sorted(by_key) == sorted([f"{stem}_b{ID_A}", f"{stem}_b{ID_B}"])
    ra, rb = by_key[f"{stem}_b{ID_A}"], by_key[f"{stem}_b{ID_B}"]
    assert ra.gait.shape == rb.gait.shape == (40, 16, 3)
    assert ra.subject == "P003" and ra.meta["action"] == 59 and ra.meta["replication"] == 2
    assert ra.meta["n_bodies_in_file"] == 4 and ra.meta["n_bodies_kept"] == 2 and ra.meta["first_frame"] == 0

    # grouped by bodyID, not slot: every track is continuous although the slots swap
    for r in (ra, rb):
        t = np.flatnonzero(r.mask.any(axis=1))               # observed frames
        step = np.linalg.norm(np.diff(r.gait[t, 0], axis=0), axis=-1) / np.diff(t)
        assert step.max() < 0.06                              # 2 m over 39 frames; a slot swap would jump ~2 m
    # the global trajectory is kept: the roots walk 2 m in opposite directions
    assert ra.gait[-1, 0, 0] - ra.gait[0, 0, 0] == pytest.approx(2.0, abs=1e-4)
    assert rb.gait[-1, 0, 0] - rb.gait[0, 0, 0] == pytest.approx(-2.0, abs=1e-4)
    # joint mapping: file joint -> canonical joint
    for file_j, canon_j in ((0, 0), (1, 1), (20, 2), (3, 3), (4, 4), (6, 6), (8, 7), (10, 9), (12, 10),
                            (14, 12), (16, 13), (18, 15)):
        np.testing.assert_allclose(ra.gait[:, canon_j], a[:, file_j], atol=1e-6)
    # tracking state 0 -> unobserved; 1 (inferred) -> observed; non-canonical joints do not matter
    want = np.ones((40, 16), bool)
    want[5:10, 12] = False
    np.testing.assert_array_equal(ra.mask, want)
    # B is absent in frames 20 and 21: masked all-False there, holding frame 19's pose
    assert not rb.mask[20:22].any() and rb.mask[:20].all() and rb.mask[22:].all()
    np.testing.assert_array_equal(rb.gait[20], rb.gait[19])
    np.testing.assert_array_equal(rb.gait[21], rb.gait[19])
    np.testing.assert_allclose(rb.gait[22, 0], b[22, 0], atol=1e-6)
    assert np.isfinite(rb.gait).all()

    skips = {s.where: s.reason for s in res.skipped}
    assert len(res.skipped) == 2 and all(s.path == str(path) for s in res.skipped)
    assert skips[f"body {ID_C}"] == "short track (5 frames)"
    assert skips[f"body {ID_D}"].startswith("implausible spread (20 frames")


def test_parse_skeleton_groups_by_body_id(tmp_path):
    path, a, b, _ = ghost_walk(tmp_path)
    bodies = parse_skeleton(path)["bodies"]
    assert list(bodies) == [ID_B, ID_A, ID_D, ID_C]  # order of first appearance (B is in slot 0 first)
    np.testing.assert_array_equal(bodies[ID_B]["frames"], [t for t in range(40) if t not in (20, 21)])
    np.testing.assert_array_equal(bodies[ID_C]["frames"], np.arange(10, 15))
    np.testing.assert_allclose(bodies[ID_A]["joints"], a, atol=1e-6)
    assert bodies[ID_A]["tracking"].dtype == np.int8
    assert bodies[ID_B]["line"] == 3 and bodies[ID_A]["line"] == 3 + 27


def test_denoising_thresholds(tmp_path):
    path, *_ = ghost_walk(tmp_path)
    res = read_ntu_file(path, min_track_frames=5, spread_ratio=20.0)  # keep the flicker and the ghost
    assert len(res.records) == 4 and res.skipped == []
    res = read_ntu_file(path, min_track_frames=39)  # B (38 frames) is now short too
    assert {s.reason for s in res.skipped} >= {"short track (38 frames)", "short track (5 frames)"}
    with pytest.raises(ValueError, match="min_track_frames"):
        read_ntu_file(path, min_track_frames=0)
    with pytest.raises(ValueError, match="spread_ratio"):
        read_ntu_file(path, spread_ratio=-1)


def test_lenient_number_formats_match_float(tmp_path):
    """Exponents, '+', tabs, runs of blanks and CRLF take the slow path and give float()'s values."""
    text = skeleton_text(single_walk(12))
    lines = text.split("\n")
    lines[4] = "1.5e-05 +0.25  3.5\t256 212 960 540 0 0 0 0 2"
    lines[5] = "-7E-1 0 4 256 212 960 540 0 0 0 0 1"
    messy = tmp_path / "S001C001P001R001A059.skeleton"
    messy.write_bytes("\r\n".join(lines).encode())
    got = parse_skeleton(messy)["bodies"][ID_A]
    assert got["joints"][0, 0].tolist() == pytest.approx([1.5e-05, 0.25, 3.5])
    assert got["joints"][0, 1].tolist() == pytest.approx([-0.7, 0.0, 4.0])
    assert got["tracking"][0, :2].tolist() == [2, 1]
    ref = [[float(v) for v in ln.split()[:3]] for ln in lines if len(ln.split()) == 12]
    np.testing.assert_array_equal(got["joints"].reshape(-1, 3), np.asarray(ref, np.float32))


# --- the broken-file corpus ---------------------------------------------------------------

def _corpus_lines() -> list[str]:
    return skeleton_text(single_walk(10)).split("\n")[:-1]  # 1 + 10 * 28 lines


def line_no(frame: int, part: str, joint: int = 0) -> int:
    """1-based line of a part of ``frame`` (0-based) in a file with one body per frame."""
    return {"count": 2, "info": 3, "njoints": 4, "joint": 5 + joint}[part] + 28 * frame


def _set(lines, n, text):
    lines[n - 1] = text
    return lines


def _field(lines, n, k, value):
    f = lines[n - 1].split()
    f[k] = value
    lines[n - 1] = " ".join(f)
    return lines


def _duplicate_body(lines, frame):
    """Frame ``frame`` announces 2 bodies and holds its body twice (same bodyID)."""
    body = lines[line_no(frame, "info") - 1: line_no(frame + 1, "count") - 1]
    return lines[: line_no(frame, "count") - 1] + ["2"] + body + lines[line_no(frame, "info") - 1:]


BROKEN = {  # name: (make lines, expected line number, expected text)
    "truncated_mid_frame": (lambda ls: ls[: line_no(3, "joint", 10)], line_no(3, "joint", 10), "truncated"),
    "truncated_mid_line": (lambda ls: ls[: line_no(3, "joint", 9)] + [ls[line_no(3, "joint", 9)][:15]],
                           line_no(3, "joint", 10), "(the file ends here: truncated)"),
    "truncated_after_info": (lambda ls: ls[: line_no(3, "info")], line_no(3, "info"), "truncated"),
    "wrong_joint_count": (lambda ls: _set(ls, line_no(2, "njoints"), "24")[: line_no(2, "joint", 24) - 1]
                          + ls[line_no(2, "joint", 24):], line_no(2, "njoints"), "expected 25 joints, got 24"),
    "non_numeric_xyz": (lambda ls: _field(ls, line_no(1, "joint", 5), 1, "abc"), line_no(1, "joint", 5),
                        "non-numeric field 'abc' (y, field 2 of 12)"),
    "non_numeric_unused": (lambda ls: _field(ls, line_no(1, "joint", 6), 8, "n/a"), line_no(1, "joint", 6),
                           "non-numeric field 'n/a' (orientationX"),
    "wrong_field_count": (lambda ls: _set(ls, line_no(4, "joint"), ls[line_no(4, "joint") - 1].rsplit(" ", 1)[0]),
                          line_no(4, "joint"), "expected 12 fields"),
    "extra_field": (lambda ls: _set(ls, line_no(4, "joint", 3), ls[line_no(4, "joint", 3) - 1] + " 7"),
                    line_no(4, "joint", 3), "got 13"),
    "bad_tracking_state": (lambda ls: _field(ls, line_no(6, "joint", 2), 11, "7"), line_no(6, "joint", 2),
                           "tracking state '7' is not 0, 1 or 2"),
    "info_field_count": (lambda ls: _set(ls, line_no(0, "info"), ls[line_no(0, "info") - 1].rsplit(" ", 1)[0]),
                         line_no(0, "info"), "expected 10 fields"),
    "info_non_numeric": (lambda ls: _field(ls, line_no(2, "info"), 7, "x"), line_no(2, "info"), "leanX"),
    "bad_body_id": (lambda ls: _field(ls, line_no(2, "info"), 0, "-5"), line_no(2, "info"), "bodyID '-5'"),
    "bad_body_count": (lambda ls: _set(ls, line_no(3, "count"), "one"), line_no(3, "count"),
                       "number of bodies in frame 4"),
    "bad_frame_count": (lambda ls: _set(ls, 1, "ten"), 1, "number of frames"),
    "zero_frames": (lambda ls: ["0"], 1, "announces 0 frames"),
    "zero_bodies": (lambda ls: ["10"] + ["0"] * 10, 1, "no bodies in any frame"),
    "empty": (lambda ls: [], 1, "empty file"),
    "blank_only": (lambda ls: ["", "  ", ""], 1, "empty file"),
    "fewer_frames": (lambda ls: _set(ls, 1, "12"), 1 + 28 * 10, "file ends after 10 of the 12 announced frames"),
    "extra_content": (lambda ls: _set(ls, 1, "9"), line_no(9, "count"), "unexpected content after the 9 announced"),
    "duplicate_body": (lambda ls: _duplicate_body(ls, 5), line_no(5, "info") + 27, "appears twice in frame 6"),
}


@pytest.mark.parametrize("case", sorted(BROKEN))
def test_broken_files(tmp_path, case):
    make, line, text = BROKEN[case]
    lines = make(_corpus_lines())
    path = tmp_path / "S001C001P001R001A059.skeleton"
    path.write_text("\n".join(lines) + ("\n" if lines and case != "truncated_mid_line" else ""))
    with pytest.raises(DataError) as ei:
        read_ntu_file(path)
    e = ei.value
    msg = str(e)
    assert path.name in msg and re.search(r"line \d+", msg), msg
    assert e.where == f"line {line}", msg
    assert text in msg, msg


def test_first_problem_in_file_order_is_reported(tmp_path):
    lines = _field(_corpus_lines(), line_no(1, "joint", 5), 0, "1,5")[: line_no(7, "joint", 3)]  # + truncated
    path = tmp_path / "S001C001P001R001A059.skeleton"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=f"line {line_no(1, 'joint', 5)}: .*non-numeric field '1,5'"):
        parse_skeleton(path)


def test_unreadable_path(tmp_path):
    with pytest.raises(DataError, match="cannot read"):
        parse_skeleton(tmp_path / "S001C001P001R001A059.skeleton")


# --- lists and folders --------------------------------------------------------------------

GOOD = ("S001C001P001R001A059", "S001C002P002R001A059", "S001C003P004R002A060", "S002C001P008R001A060")
BROKEN_STEM = "S001C001P003R001A059"
OTHER_ACTION = "S001C001P001R001A001"


def make_corpus(root: Path, n_frames: int = 16) -> Path:
    sk = root / "nturgb+d_skeletons"
    for i, stem in enumerate(GOOD + (OTHER_ACTION,)):
        write_skeleton(sk / ("sub" if i % 2 else "") / f"{stem}.skeleton", pair_walk(n_frames, seed=i))
    text = skeleton_text(pair_walk(n_frames)).split("\n")
    (sk / f"{BROKEN_STEM}.skeleton").write_text("\n".join(text[:100]) + "\n")   # truncated
    return sk


def test_read_missing_list(tmp_path):
    p = tmp_path / "NTU_RGBD_samples_with_missing_skeletons.txt"
    p.write_text("Samples with missing skeletons:\n\n  S001C002P005R002A008  \r\nS001C001P001R001A059.skeleton\n"
                 "\n# comment\nS17C002P008R001A060\n")
    assert read_missing_list(p) == {"S001C002P005R002A008", "S001C001P001R001A059"}
    with pytest.raises(DataError, match="not found"):
        read_missing_list(tmp_path / "nope.txt")


def test_list_ntu_files(tmp_path):
    sk = make_corpus(tmp_path)
    (sk / "notes.skeleton").write_text("x")
    got = list_ntu_files(tmp_path)
    assert {f.stem for f in got} == set(GOOD) | {BROKEN_STEM} and len(got) == 5
    assert got == sorted(got)
    assert {f.stem for f in list_ntu_files(tmp_path, actions=(60,))} == {GOOD[2], GOOD[3]}
    assert OTHER_ACTION in {f.stem for f in list_ntu_files(tmp_path, actions=None)}
    assert GOOD[0] not in {f.stem for f in list_ntu_files(tmp_path, missing={GOOD[0]})}
    with pytest.raises(DataError, match=r"no \.skeleton files for actions A099.*found 7 \.skeleton files"):
        list_ntu_files(tmp_path, actions=(99,))
    with pytest.raises(DataError, match="not found"):
        list_ntu_files(tmp_path / "absent")


def test_read_dir_on_error(tmp_path):
    make_corpus(tmp_path)
    with pytest.raises(DataError, match=f"{BROKEN_STEM}.skeleton: line \\d+: .*truncated"):
        read_ntu_dir(tmp_path, progress=False, workers=1)
    res = read_ntu_dir(tmp_path, on_error="skip", progress=False, workers=1)
    assert sorted({r.sequence for r in res.records}) == sorted(GOOD)
    assert len(res.records) == 2 * len(GOOD)
    assert len(res.skipped) == 1
    s = res.skipped[0]
    assert s.where == "file" and s.path.endswith(f"{BROKEN_STEM}.skeleton") and re.match(r"line \d+: ", s.reason)


def test_read_dir_filters_and_misnamed(tmp_path, caplog):
    sk = make_corpus(tmp_path)
    (tmp_path / "missing.txt").write_text(f"header\n\n {GOOD[0]} \n{BROKEN_STEM}\n")
    write_skeleton(sk / "walk_copy.skeleton", pair_walk(16))
    with caplog.at_level(logging.INFO, logger="ewarenet.data.formats.ntu"):
        res = read_ntu_dir(tmp_path, missing_list=tmp_path / "missing.txt", progress=False, workers=1)
    assert sorted({r.sequence for r in res.records}) == sorted(GOOD[1:])
    assert [(Path(s.path).name, s.where) for s in res.skipped] == [("walk_copy.skeleton", "file")]
    assert "not an NTU sample name" in res.skipped[0].reason
    assert re.search(r"3 files read, 6 records; 1 files skipped \(0 broken, 1 misnamed, 0 broken symlinks\); 0 bodies dropped",
                     caplog.text)
    res = read_ntu_dir(tmp_path, actions=(60,), progress=False, workers=1)
    assert sorted({r.meta["action"] for r in res.records}) == [60]
    with pytest.raises(DataError, match="not found"):
        read_ntu_dir(tmp_path / "absent", progress=False)
    with pytest.raises(ValueError, match="on_error"):
        read_ntu_dir(tmp_path, on_error="ignore")


def test_read_dir_reports_dropped_bodies(tmp_path, caplog):
    ghost_walk(tmp_path)
    with caplog.at_level(logging.INFO, logger="ewarenet.data.formats.ntu"):
        res = read_ntu_dir(tmp_path, progress=False, workers=1)
    assert len(res.records) == 2
    assert sorted(s.where for s in res.skipped) == sorted([f"body {ID_C}", f"body {ID_D}"])
    assert "2 bodies dropped (25 body-frames" in caplog.text


def _records_equal(a, b):
    assert [r.key for r in a.records] == [r.key for r in b.records]
    for x, y in zip(a.records, b.records):
        np.testing.assert_array_equal(x.gait, y.gait)
        np.testing.assert_array_equal(x.mask, y.mask)
        assert (x.meta, x.subject, x.sequence, x.source, x.fps) == (y.meta, y.subject, y.sequence, y.source, y.fps)
    assert a.skipped == b.skipped


@pytest.fixture
def count_parses(monkeypatch):
    calls = []
    real = ntu.parse_skeleton

    def counting(path):
        calls.append(Path(path).name)
        return real(path)

    monkeypatch.setattr(ntu, "parse_skeleton", counting)
    return calls


def test_cache(tmp_path, monkeypatch, count_parses):
    make_corpus(tmp_path / "data", n_frames=14)
    cache = tmp_path / "cache"
    kw = dict(on_error="skip", progress=False, workers=1, cache_dir=cache)
    first = read_ntu_dir(tmp_path / "data", **kw)
    assert len(count_parses) == 5                                   # 4 good + the broken one
    files = list(cache.glob("ntu-*.npz"))
    assert len(files) == 1

    count_parses.clear()
    second = read_ntu_dir(tmp_path / "data", **kw)
    assert count_parses == []                                       # served from the cache
    _records_equal(first, second)

    # another config is another key
    read_ntu_dir(tmp_path / "data", min_track_frames=5, **kw)
    assert len(count_parses) == 5 and len(list(cache.glob("ntu-*.npz"))) == 2

    # a cache written by another reader version is never used ...
    count_parses.clear()
    monkeypatch.setattr(ntu, "READER_VERSION", 2)
    read_ntu_dir(tmp_path / "data", **kw)
    assert len(count_parses) == 5
    v2 = [f for f in cache.glob("ntu-*.npz") if folder.cache_info(f)["reader_version"] == 2]
    assert len(v2) == 1 and v2[0] not in files
    # ... even when it sits under this version's key
    monkeypatch.setattr(ntu, "READER_VERSION", 1)
    shutil.copy(v2.pop(), files[0])
    count_parses.clear()
    third = read_ntu_dir(tmp_path / "data", **kw)
    assert len(count_parses) == 5
    _records_equal(first, third)
    assert folder.cache_info(files[0])["reader_version"] == 1

    # a corrupt cache is rebuilt
    files[0].write_bytes(b"not a cache")
    count_parses.clear()
    fourth = read_ntu_dir(tmp_path / "data", **kw)
    assert len(count_parses) == 5
    _records_equal(first, fourth)
    count_parses.clear()
    read_ntu_dir(tmp_path / "data", **kw)
    assert count_parses == []

    # a "skip" result that left a broken file out never answers a "raise" call
    with pytest.raises(DataError, match=BROKEN_STEM):
        read_ntu_dir(tmp_path / "data", **{**kw, "on_error": "raise"})
    count_parses.clear()

    # a changed input file changes the key
    write_skeleton(tmp_path / "data" / "nturgb+d_skeletons" / f"{GOOD[0]}.skeleton", pair_walk(15))
    read_ntu_dir(tmp_path / "data", **kw)
    assert len(count_parses) == 5


def test_cache_key_uses_reader_version(tmp_path):
    sk = make_corpus(tmp_path)
    files = list_ntu_files(sk)
    assert folder.cache_key("ntu", 1, {}, files, sk) != folder.cache_key("ntu", 2, {}, files, sk)


def test_workers_give_identical_records(tmp_path):
    sk = tmp_path / "many"
    for i in range(8):
        write_skeleton(sk / f"S001C00{i % 3 + 1}P{i + 1:03d}R001A0{59 + i % 2}.skeleton", pair_walk(14, seed=i))
    (sk / "S003C001P001R001A059.skeleton").write_text("3\n1\n")  # truncated
    serial = read_ntu_dir(sk, on_error="skip", progress=False, workers=1)
    parallel = read_ntu_dir(sk, on_error="skip", progress=False, workers=2)
    assert len(serial.records) == 16 and len(serial.skipped) == 1
    _records_equal(serial, parallel)
    with pytest.raises(DataError, match="S003C001P001R001A059.skeleton: line 2: .*truncated"):
        read_ntu_dir(sk, progress=False, workers=2)   # the worker's error reaches the caller intact
