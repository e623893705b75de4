"""PoseTrack reader: format-exact fixtures, gaps, joint mapping, motion selection, the bad-input
corpus, the folder reader and its cache, and the real sample files."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ewarenet.data.formats import posetrack
from ewarenet.data.formats.posetrack import (
    READER_VERSION,
    WALKING_BAND,
    list_posetrack_files,
    read_posetrack_dir,
    read_posetrack_file,
)
from ewarenet.data.records import DataError
from ewarenet.data.skeleton import COCO17_NAMES, COCO17_LIMBS, JOINT_INDEX

FPS = 30.0
KP = {n: i for i, n in enumerate(COCO17_NAMES)}
# COCO-17 offsets from the mid-hip point, in body heights, image y down (ears are never annotated)
OFFSETS = {
    "nose": (0.02, -0.43), "head_bottom": (0.0, -0.38), "head_top": (0.0, -0.50),
    "left_ear": None, "right_ear": None,
    "left_shoulder": (0.12, -0.30), "right_shoulder": (-0.12, -0.30),
    "left_elbow": (0.14, -0.15), "right_elbow": (-0.14, -0.15),
    "left_wrist": (0.15, -0.02), "right_wrist": (-0.15, -0.02),
    "left_hip": (0.07, 0.0), "right_hip": (-0.07, 0.0),
    "left_knee": (0.07, 0.25), "right_knee": (-0.07, 0.25),
    "left_ankle": (0.07, 0.50), "right_ankle": (-0.07, 0.50),
}
# what the reader measures as body height: mean(head_bottom, head_top) (-0.44) to the ankles (+0.5)
MEASURED_HEIGHT = 0.94


# --- fixture writer: PoseTrack18 layout -----------------------------------------------------

def person(x: float, y: float, height: float, hidden: tuple[str, ...] = (), phase: float = 0.0) -> list[float]:
    """51 floats: 17 x [x, y, v] for a person whose mid-hip is at (x, y) pixels."""
    out: list[float] = []
    for name in COCO17_NAMES:
        off = OFFSETS[name]
        if off is None or name in hidden:
            out += [0.0, 0.0, 0.0]  # PoseTrack writes invisible joints as 0, 0, 0
            continue
        swing = 0.04 * height * math.sin(phase) * (1 if "left" in name else -1) if "ankle" in name else 0.0
        out += [round(x + off[0] * height + swing, 2), round(y + off[1] * height, 2), 1.0]
    return out


def walker(frames, x0: float, y0: float, height: float, speed_bh: float, fps: float = FPS) -> dict:
    """{frame: keypoints} of a person moving right at ``speed_bh`` measured body heights per second."""
    step = speed_bh * MEASURED_HEIGHT * height / fps
    return {f: person(x0 + step * f, y0, height, phase=0.3 * f) for f in frames}


def image_id(vid: str, frame: int) -> int:
    return int(f"1{vid}{frame:04d}")  # PoseTrack18's scheme: 1 + video id + 4-digit frame


def write_posetrack(path: Path, videos: list[dict], *, vid_id: bool = True, frame_id: bool = True,
                    person_ids: dict | None = None, shuffle: bool = False) -> Path:
    """Videos ``{"vid": "000342", "nframes": 60, "tracks": {track_id: {frame: keypoints51}}}``
    -> one PoseTrack18-style JSON: every frame in images[] (``is_labeled`` where annotated)."""
    images, annotations = [], []
    for v in videos:
        vid, tracks = v["vid"], v["tracks"]
        labelled = {f for t in tracks.values() for f in t}
        for f in range(v["nframes"]):
            im = {"has_no_densepose": True, "is_labeled": f in labelled,
                  "file_name": f"images/val/{vid}_mpii_test/{f:06d}.jpg", "nframes": v["nframes"],
                  "id": image_id(vid, f), "width": 1920, "height": 1080,
                  "ignore_regions_x": [], "ignore_regions_y": []}
            if frame_id:
                im["frame_id"] = image_id(vid, f)
            if vid_id:
                im["vid_id"] = vid
            images.append(im)
        for tid, frames in tracks.items():
            for f, kp in frames.items():
                xs = [kp[3 * i] for i in range(17) if kp[3 * i + 2] > 0]
                ys = [kp[3 * i + 1] for i in range(17) if kp[3 * i + 2] > 0]
                ann = {"bbox_head": [xs[0] - 10, ys[0] - 10, 20, 20] if xs else [0, 0, 0, 0],
                       "keypoints": kp, "track_id": tid, "image_id": image_id(vid, f),
                       "bbox": [min(xs), min(ys), max(xs) - min(xs), max(ys) - min(ys)] if xs else [0, 0, 0, 0],
                       "scores": [], "category_id": 1, "id": int(f"{image_id(vid, f)}{tid:02d}"),
                       "iscrowd": False, "num_keypoints": len(xs)}
                if person_ids is not None and (vid, tid) in person_ids:
                    ann["person_id"] = person_ids[(vid, tid)]
                annotations.append(ann)
    if shuffle:  # the reader must order by frame, not by position in the file
        rng = np.random.default_rng(0)
        images = [images[i] for i in rng.permutation(len(images))]
        annotations = [annotations[i] for i in rng.permutation(len(annotations))]
    doc = {"categories": [{"supercategory": "person", "id": 1, "name": "person",
                           "keypoints": list(COCO17_NAMES),
                           "skeleton": [[16, 14], [14, 12], [17, 15], [15, 13], [12, 13], [6, 12], [7, 13],
                                        [6, 7], [6, 8], [7, 9], [8, 10], [9, 11], [2, 3], [1, 2], [1, 3],
                                        [2, 4], [3, 5], [4, 6], [5, 7]]}],
           "images": images, "annotations": annotations}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc))
    return path


def multi_track_video(vid: str = "000342") -> dict:
    """Track 0: 40 consecutive frames; track 1: frames 0-9 and 13-24 (3 frames missing);
    track 2: one frame."""
    return {"vid": vid, "nframes": 50, "tracks": {
        0: walker(range(40), 300, 700, 400, 1.0),
        1: walker([*range(10), *range(13, 25)], 1200, 800, 300, 0.8),
        2: walker([5], 900, 600, 200, 0.0),
    }}


def by_key(result) -> dict:
    return {r.key: r for r in result.records}


# --- layout, grouping, gaps ---------------------------------------------------------------

def test_multi_track_split(tmp_path):
    f = write_posetrack(tmp_path / "000342_mpii_test.json", [multi_track_video()])
    res = read_posetrack_file(f)
    recs = by_key(res)
    assert list(recs) == ["000342_t0", "000342_t1_part0", "000342_t1_part1"]
    assert [r.num_frames for r in recs.values()] == [40, 10, 12]
    assert res.summary()["skipped_by_reason"] == {"track of 1 frame": 1}
    assert res.skipped[0].where == "000342_t2" and res.skipped[0].path == str(f)
    for r in res.records:
        assert r.gait.dtype == np.float32 and r.gait.shape[1:] == (16, 2)  # 2D, never invented depth
        assert r.mask.shape == r.gait.shape[:2] and r.mask.dtype == bool
        assert r.subject == r.sequence == "000342" and r.emotion == -1 and r.source == str(f)
        assert r.fps == FPS
    p1 = recs["000342_t1_part1"]
    assert p1.meta["part"] == 1 and p1.meta["frame_ids"][0] == image_id("000342", 13)
    assert p1.meta["first_image"].endswith("000013.jpg") and p1.meta["last_image"].endswith("000024.jpg")
    t0 = recs["000342_t0"]
    # pixel coordinates kept: root = mid-hips of the walker at frame 0 = (300, 700)
    np.testing.assert_allclose(t0.gait[0, 0], [300, 700], atol=0.01)
    bx, by_, bw, bh = t0.meta["bbox_median"]
    assert bh == pytest.approx(400, abs=1) and bx > 0


def test_multi_track_mask(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    recs = by_key(read_posetrack_file(f, gaps="mask"))
    assert list(recs) == ["000342_t0", "000342_t1"]
    t1 = recs["000342_t1"]
    assert t1.num_frames == 25 and t1.meta["num_annotated"] == 22
    assert not t1.mask[10:13].any() and t1.mask[[9, 13]].any(axis=1).all()
    np.testing.assert_array_equal(t1.gait[10:13], np.repeat(t1.gait[9:10], 3, axis=0))  # held
    assert t1.meta["frame_ids"] == [image_id("000342", i) for i in range(25)]
    # the same annotated rows as the split pieces
    split = by_key(read_posetrack_file(f))
    np.testing.assert_array_equal(t1.gait[:10], split["000342_t1_part0"].gait)
    np.testing.assert_array_equal(t1.gait[13:], split["000342_t1_part1"].gait)


def test_max_gap_and_sparse_annotation(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    recs = by_key(read_posetrack_file(f, max_gap=4))
    assert recs["000342_t1"].num_frames == 22 and recs["000342_t1"].meta["uniform_step"] is False
    # val/test style: every 4th frame annotated. max_gap=1 leaves only one-frame pieces...
    sparse = {"vid": "000007", "nframes": 60, "tracks": {0: walker(range(0, 60, 4), 400, 700, 300, 1.0)}}
    g = write_posetrack(tmp_path / "sparse.json", [sparse])
    res = read_posetrack_file(g)
    assert res.records == [] and res.summary()["skipped_by_reason"] == {"track of 1 frame": 15}
    # ...max_gap = the step keeps the track, its rows at fps / 4, and the speed still per second
    (r,) = read_posetrack_file(g, max_gap=4).records
    assert r.num_frames == 15 and r.fps == FPS / 4 and r.meta["frame_step"] == 4 and r.meta["uniform_step"]
    assert r.meta["root_speed"] == pytest.approx(1.0, rel=0.02)
    (m,) = read_posetrack_file(g, gaps="mask").records
    assert m.num_frames == 57 and m.fps == FPS and m.mask.any(axis=1).sum() == 15


def test_order_by_frame_and_fallbacks(tmp_path):
    video = multi_track_video()
    ref = by_key(read_posetrack_file(write_posetrack(tmp_path / "a.json", [video])))
    # shuffled images/annotations, no frame_id (order of images by id), no vid_id (the file's stem)
    f = write_posetrack(tmp_path / "clip07.json", [video], vid_id=False, frame_id=False, shuffle=True)
    res = read_posetrack_file(f)
    assert [r.key for r in res.records] == ["clip07_t0", "clip07_t1_part0", "clip07_t1_part1"]
    for r in res.records:
        other = ref[r.key.replace("clip07", "000342")]
        np.testing.assert_array_equal(r.gait, other.gait)
        assert r.meta["frame_order"] == "image order" and r.sequence == "clip07"
    assert res.records[1].meta["frame_ids"] == list(range(10))


def test_merged_videos_group_by_vid_id(tmp_path):
    a, b = multi_track_video("000001"), multi_track_video("000002")
    res = read_posetrack_file(write_posetrack(tmp_path / "merged.json", [a, b]))
    assert {r.sequence for r in res.records} == {"000001", "000002"}
    assert len(res.records) == 6 and len({r.key for r in res.records}) == 6


def test_posetrack21_person_id(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()], person_ids={("000342", 0): 7})
    recs = by_key(read_posetrack_file(f))
    assert recs["000342_t0"].subject == "person7" and recs["000342_t0"].meta["person_id"] == 7
    assert recs["000342_t1_part0"].subject == "000342"


# --- joint mapping -------------------------------------------------------------------------

def one_frame(tmp_path, kps: list[list[float]]) -> list:
    video = {"vid": "000005", "nframes": 1, "tracks": {t: {0: kp} for t, kp in enumerate(kps)}}
    return read_posetrack_file(write_posetrack(tmp_path / "m.json", [video]), min_frames=1).records


def test_joint_mapping(tmp_path):
    x, y, h = 1500.0, 900.0, 500.0
    full = person(x, y, h)
    no_bottom = person(x, y, h, hidden=("head_bottom",))
    nose_only = person(x, y, h, hidden=("head_bottom", "head_top"))
    no_head = person(x, y, h, hidden=("head_bottom", "head_top", "nose"))
    no_lhip = person(x, y, h, hidden=("left_hip",))
    no_rshoulder = person(x, y, h, hidden=("right_shoulder",))
    r_full, r_bottom, r_nose, r_none, r_lhip, r_rsh = one_frame(
        tmp_path, [full, no_bottom, nose_only, no_head, no_lhip, no_rshoulder])
    kp = np.array(full).reshape(17, 3)[:, :2]
    g, m = r_full.gait[0], r_full.mask[0]
    assert m.all()
    for c, k in COCO17_LIMBS.items():
        np.testing.assert_allclose(g[c], kp[k])                           # limbs picked, pixels kept
    J = JOINT_INDEX
    np.testing.assert_allclose(g[J["root"]], (kp[KP["left_hip"]] + kp[KP["right_hip"]]) / 2)
    np.testing.assert_allclose(g[J["neck"]], (kp[KP["left_shoulder"]] + kp[KP["right_shoulder"]]) / 2)
    np.testing.assert_allclose(g[J["spine"]], (g[J["root"]] + g[J["neck"]]) / 2)
    np.testing.assert_allclose(g[J["head"]], (kp[KP["head_bottom"]] + kp[KP["head_top"]]) / 2)
    np.testing.assert_allclose(r_bottom.gait[0, J["head"]], kp[KP["head_top"]])
    np.testing.assert_allclose(r_nose.gait[0, J["head"]], kp[KP["nose"]])
    assert not r_none.mask[0, J["head"]] and r_none.mask[0].sum() == 15
    assert not r_lhip.mask[0, [J["root"], J["spine"], J["left_hip"]]].any()
    assert r_lhip.mask[0, J["neck"]] and np.all(r_lhip.gait[0, J["root"]] == 0)
    assert not r_rsh.mask[0, [J["neck"], J["spine"], J["right_shoulder"]]].any() and r_rsh.mask[0, J["root"]]


# --- motion selection ----------------------------------------------------------------------

def test_speed_band(tmp_path):
    video = {"vid": "000100", "nframes": 60, "tracks": {
        0: walker(range(60), 900, 700, 400, 0.0),     # standing
        1: walker(range(60), 200, 700, 400, 1.0),     # walking
        2: walker(range(60), 300, 500, 120, 1.0),     # walking, small (far away): same normalised speed
        3: walker(range(60), 100, 900, 300, 10.0),    # too fast (a camera pan, a bad track)
    }}
    f = write_posetrack(tmp_path / "v.json", [video])
    every = by_key(read_posetrack_file(f))
    speeds = [every[f"000100_t{i}"].meta["root_speed"] for i in range(4)]
    assert speeds == pytest.approx([0.0, 1.0, 1.0, 10.0], abs=0.02)
    assert every["000100_t1"].meta["body_height_px"] == pytest.approx(MEASURED_HEIGHT * 400, rel=0.02)
    res = read_posetrack_file(f, speed_band=WALKING_BAND)
    assert [r.key for r in res.records] == ["000100_t1", "000100_t2"]
    reasons = {s.where: s.reason for s in res.skipped}
    assert reasons == {"000100_t0": "root speed 0.00 body heights/s outside [0.25, 3.0]",
                       "000100_t3": "root speed 10.00 body heights/s outside [0.25, 3.0]"}
    # speed is per second: the same motion annotated at 15 fps reads as half the speed
    slow = read_posetrack_file(f, fps=15.0, speed_band=(0.4, 0.6))
    assert [r.key for r in slow.records] == ["000100_t1", "000100_t2"]


def test_config_errors(tmp_path):
    f = write_posetrack(tmp_path / "v.json", [multi_track_video()])
    for kw in ({"gaps": "fill"}, {"max_gap": 0}, {"min_frames": 0}, {"fps": 0}, {"speed_band": (3.0, 1.0)},
               {"speed_band": "fast"}):
        with pytest.raises(ValueError):
            read_posetrack_file(f, **kw)


# --- the bad-input corpus -------------------------------------------------------------------

def good_doc(tmp_path) -> dict:
    return json.loads(write_posetrack(tmp_path / "good.json", [multi_track_video()]).read_text())


def _set(doc, j, field, value):
    doc["annotations"][j][field] = value
    return doc


def _del(doc, j, field):
    del doc["annotations"][j][field]
    return doc


def _dup(doc):
    doc["annotations"].append(dict(doc["annotations"][3]))
    return doc


def _nan(doc):
    doc["annotations"][3]["keypoints"][16] = float("nan")
    return doc


def _bad_value(value):
    def f(doc):
        doc["annotations"][3]["keypoints"][4] = value
        return doc
    return f


BROKEN = {  # name: (mutation of the good document or raw text, where, problem)
    "not_json": ('{"images": [{"id": 1}\n  "annotations": []}', "line 2 column 3", "not valid JSON"),
    "empty": ("", "line 1 column 1", "not valid JSON"),
    "top_level_list": ("[1, 2, 3]", "top level", "expected an object"),
    "no_annotations": (lambda d: {k: v for k, v in d.items() if k != "annotations"}, "top level",
                       "no 'annotations' key"),
    "no_keypoints": (lambda d: _del(d, 3, "keypoints"), "annotations[3]", "no 'keypoints'"),
    "no_image_id": (lambda d: _del(d, 3, "image_id"), "annotations[3]", "no 'image_id'"),
    "no_track_id": (lambda d: _del(d, 3, "track_id"), "annotations[3]", "no 'track_id'"),
    "keypoints_48": (lambda d: _set(d, 3, "keypoints", [0.0] * 48), "annotations[3]", "has 48 values, expected 51"),
    "keypoint_string": (_bad_value("abc"), "annotations[3]", "keypoints[4] (head_bottom y) is a JSON str"),
    "keypoint_numeric_string": (_bad_value("12.5"), "annotations[3]", "keypoints[4] (head_bottom y) is a JSON str"),
    "keypoint_null": (_bad_value(None), "annotations[3]", "keypoints[4] (head_bottom y) is a JSON NoneType"),
    "keypoint_nan": (_nan, "annotations[3]", "keypoints[16] (left_shoulder y) is not finite"),
    "unknown_image_id": (lambda d: _set(d, 3, "image_id", 999), "annotations[3]", "image_id 999 is not in images[]"),
    "duplicate": (_dup, f"annotations[{40 + 22 + 1}]", "duplicate annotation: video '000342' track 0"),
    "image_without_id": (lambda d: (d["images"][0].pop("id"), d)[1], "images[0]", "no 'id'"),
}


def write_broken(tmp_path: Path, name: str) -> Path:
    spec = BROKEN[name][0]
    path = tmp_path / f"{name}.json"
    path.write_text(spec if isinstance(spec, str) else json.dumps(spec(good_doc(tmp_path))))
    return path


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_file(tmp_path, name):
    path = write_broken(tmp_path, name)
    _, where, problem = BROKEN[name]
    with pytest.raises(DataError) as exc:
        read_posetrack_file(path)
    e = exc.value
    assert type(e) is DataError  # not a JSONDecodeError / KeyError passing as a ValueError
    assert e.path == str(path) and e.where == where and problem in e.problem, str(e)
    assert str(path) in str(e)


def test_one_frame_track_is_a_skip_not_an_error(tmp_path):
    res = read_posetrack_file(write_posetrack(tmp_path / "v.json", [multi_track_video()]), min_frames=3)
    assert len(res.records) == 3 and res.summary()["skipped_by_reason"] == {"track of 1 frame": 1}


# --- folder reader --------------------------------------------------------------------------

def make_tree(root: Path, n_train: int = 3, n_val: int = 2) -> list[Path]:
    files = []
    for i in range(n_train):
        files.append(write_posetrack(root / "annotations" / "train" / f"{i:06d}_mpii_train.json",
                                     [multi_track_video(f"{i:06d}")]))
    for i in range(n_val):
        vid = f"{100 + i:06d}"
        files.append(write_posetrack(root / "annotations" / "val" / f"{vid}_mpii_test.json",
                                     [multi_track_video(vid)]))
    return files


def test_list_files(tmp_path):
    files = make_tree(tmp_path)
    assert list_posetrack_files(tmp_path) == sorted(files)
    with pytest.raises(DataError, match="not found") as exc:
        list_posetrack_files(tmp_path / "missing")
    assert exc.value.path == str(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataError, match=r"no \*\.json") as exc:
        list_posetrack_files(tmp_path / "empty")
    assert exc.value.path == str(tmp_path / "empty")


def test_dir_split_and_on_error(tmp_path):
    make_tree(tmp_path)
    res = read_posetrack_dir(tmp_path, progress=False)
    assert len(res.records) == 5 * 3 and res.summary()["skipped_by_reason"] == {"track of 1 frame": 5}
    val = read_posetrack_dir(tmp_path, split="val", progress=False)
    assert {r.sequence for r in val.records} == {"000100", "000101"}
    with pytest.raises(DataError, match="folder named 'test'"):
        read_posetrack_dir(tmp_path, split="test", progress=False)

    bad = tmp_path / "annotations" / "train" / "000001_mpii_train.json"   # sorts between good files
    bad.write_text(json.dumps({"images": [], "annotations": [{"image_id": 1}]}))
    with pytest.raises(DataError) as exc:
        read_posetrack_dir(tmp_path, on_error="raise", progress=False)
    assert exc.value.path == str(bad) and exc.value.where == "annotations[0]"
    res = read_posetrack_dir(tmp_path, on_error="skip", progress=False)
    assert len(res.records) == 4 * 3
    file_skips = [s for s in res.skipped if s.path == str(bad)]
    assert len(file_skips) == 1 and file_skips[0].where == "file" and file_skips[0].reason.startswith("annotations[0]: ")
    assert "000001" not in {r.sequence for r in res.records}
    with pytest.raises(ValueError):
        read_posetrack_dir(tmp_path, on_error="ignore")


def test_dir_key_clash_prefixed(tmp_path):
    video = multi_track_video("000009")
    write_posetrack(tmp_path / "000009_mpii_test.json", [video])
    write_posetrack(tmp_path / "merged_val.json", [video, multi_track_video("000010")])
    res = read_posetrack_dir(tmp_path, progress=False)
    keys = [r.key for r in res.records]
    assert len(keys) == len(set(keys)) == 9
    assert "000009_mpii_test/000009_t0" in keys and "merged_val/000009_t0" in keys and "000010_t0" in keys
    assert {r.subject for r in res.records if r.key.endswith("000009_t0")} == {"000009"}


def _count_reads(monkeypatch) -> list:
    calls = []
    real = posetrack._read_file

    def counting(path, **kw):
        calls.append(Path(path).name)
        return real(path, **kw)

    monkeypatch.setattr(posetrack, "_read_file", counting)
    return calls


def _same(a, b) -> None:
    assert [r.key for r in a.records] == [r.key for r in b.records]
    assert [(s.path, s.where, s.reason) for s in a.skipped] == [(s.path, s.where, s.reason) for s in b.skipped]
    for x, y in zip(a.records, b.records):
        np.testing.assert_array_equal(x.gait, y.gait)
        np.testing.assert_array_equal(x.mask, y.mask)
        assert x.meta == y.meta and x.fps == y.fps and x.subject == y.subject


def test_dir_cache(tmp_path, monkeypatch):
    root, cache = tmp_path / "data", tmp_path / "cache"
    make_tree(root, 2, 1)
    calls = _count_reads(monkeypatch)
    kw = dict(workers=1, progress=False, cache_dir=cache)
    first = read_posetrack_dir(root, **kw)
    assert len(calls) == 3
    second = read_posetrack_dir(root, **kw)
    assert len(calls) == 3                      # served from the cache
    _same(first, second)
    read_posetrack_dir(root, gaps="mask", **kw)
    assert len(calls) == 6                      # another config, another key

    monkeypatch.setattr(posetrack, "READER_VERSION", READER_VERSION + 1)
    _same(first, read_posetrack_dir(root, **kw))
    assert len(calls) == 9                      # a cache of another reader version is not trusted
    monkeypatch.setattr(posetrack, "READER_VERSION", READER_VERSION)

    caches = sorted(cache.glob("posetrack-*.npz"), key=os.path.getmtime)
    assert len(caches) == 3
    for p in caches:
        p.write_bytes(b"not a cache")
    _same(first, read_posetrack_dir(root, **kw))
    assert len(calls) == 12                     # a corrupt cache is rebuilt...
    read_posetrack_dir(root, **kw)
    assert len(calls) == 12                     # ...and trusted again once rewritten


def test_workers_2_equals_1(tmp_path):
    make_tree(tmp_path, 6, 3)  # >= 8 files, so read_files really uses a process pool
    one = read_posetrack_dir(tmp_path, workers=1, progress=False, speed_band=WALKING_BAND)
    two = read_posetrack_dir(tmp_path, workers=2, progress=False, speed_band=WALKING_BAND)
    assert len(one.records) == 27
    _same(one, two)


def test_no_torch_import():
    code = ("import sys; import ewarenet.data.formats.posetrack; "
            "sys.exit('torch' in sys.modules or 'lightning' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0


# --- the real sample files -------------------------------------------------------------------

def _real(shared_data: Path) -> Path:
    d = shared_data / "posetrack"
    if not d.is_dir():
        pytest.skip(f"no PoseTrack samples at {d}")
    return d


def test_real_files_one_labelled_frame(shared_data):
    d = _real(shared_data)
    for f in list_posetrack_files(d):
        n_ann = len(json.loads(f.read_text())["annotations"])
        res = read_posetrack_file(f)
        assert res.records == [] and res.summary()["skipped_by_reason"] == {"track of 1 frame": n_ann}


def test_real_files_min_frames_1(shared_data):
    d = _real(shared_data)
    for f in list_posetrack_files(d):
        doc = json.loads(f.read_text())
        res = read_posetrack_file(f, min_frames=1)
        assert len(res.records) == len(doc["annotations"]) and res.skipped == []
        for r, a in zip(res.records, doc["annotations"]):  # one annotation per track, in file order
            assert r.key == f"{r.sequence}_t{a['track_id']}" and r.gait.shape == (1, 16, 2)
            kp = np.array(a["keypoints"], dtype=float).reshape(17, 3)
            vis = kp[:, 2] > 0
            for c, k in COCO17_LIMBS.items():
                assert r.mask[0, c] == vis[k]
                if vis[k]:
                    np.testing.assert_allclose(r.gait[0, c], kp[k, :2], rtol=1e-6)
            assert r.mask[0, 0] == (vis[11] and vis[12])
            assert r.mask[0, 2] == (vis[5] and vis[6])
            assert r.mask[0, 1] == (vis[5] and vis[6] and vis[11] and vis[12])
            assert r.mask[0, 3] == (vis[0] or vis[1] or vis[2])
            assert np.all(r.gait[0][~r.mask[0]] == 0)


def test_real_merged_val_groups_three_videos(shared_data):
    d = _real(shared_data)
    merged = read_posetrack_file(d / "test_posetrack18_val.json", min_frames=1)
    counts = {}
    for r in merged.records:
        counts[r.sequence] = counts.get(r.sequence, 0) + 1
    assert counts == {"012834": 11, "009473": 2, "003418": 1}
    for vid, n in counts.items():  # the same tracks as the per-video files
        single = by_key(read_posetrack_file(d / f"{vid}_mpii_test.json", min_frames=1))
        assert len(single) == n
        for r in merged.records:
            if r.sequence == vid:
                np.testing.assert_array_equal(r.gait, single[r.key].gait)
                np.testing.assert_array_equal(r.mask, single[r.key].mask)
    res = read_posetrack_dir(d, min_frames=1, progress=False)
    assert len(res.records) == 28 and len({r.key for r in res.records}) == 28


def test_malformed_bbox_only_drops_out_of_the_median(tmp_path):
    doc = good_doc(tmp_path)
    doc["annotations"][0]["bbox"] = "abc"
    doc["annotations"][1]["bbox"] = [1.0, 2.0, float("nan"), 4.0]
    del doc["annotations"][2]["bbox"]
    f = tmp_path / "boxes.json"
    f.write_text(json.dumps(doc))
    expected = np.median([a["bbox"] for a in doc["annotations"][3:40]], axis=0)
    got = by_key(read_posetrack_file(f))["000342_t0"].meta["bbox_median"]
    np.testing.assert_allclose(got, expected)
    for a in doc["annotations"][:40]:
        a["bbox"] = None
    f.write_text(json.dumps(doc))
    assert by_key(read_posetrack_file(f))["000342_t0"].meta["bbox_median"] is None


def test_speed_band_unmeasurable_is_a_counted_skip(tmp_path):
    video = multi_track_video()
    video["tracks"][3] = {f: person(500 + f, 600, 300, hidden=("left_hip",)) for f in range(10)}  # no root
    f = write_posetrack(tmp_path / "v.json", [video])
    res = read_posetrack_file(f, min_frames=1, speed_band=(0.0, math.inf))
    reasons = {s.where: s.reason for s in res.skipped}
    assert set(reasons) == {"000342_t2", "000342_t3"}
    assert all(r.startswith("root speed not measurable") for r in reasons.values())
    assert by_key(read_posetrack_file(f))["000342_t3"].meta["root_speed"] is None  # kept without a band
