"""PoseTrack reader throughput on this machine.

    python benchmarks/bench_readers_posetrack.py [--videos 100] [--tracks 10] [--repeats 3] [--quick]

Writes PoseTrack18-style JSON (one file per video: every frame in images[], ~10 tracks per video
of 30-150 consecutive annotated frames, ears never annotated, ~15% other joints occluded) to a
temporary folder, then prints the parse throughput of ``read_posetrack_dir`` in annotated
person-frames per second (one annotation = one person in one frame), serial and with 2 workers,
and the time of a second ``read_posetrack_dir`` call served from its cache. Printed, not asserted.
``--quick``: 3 videos of 2 tracks, one repeat (for the test that keeps every benchmark running;
its numbers mean nothing).
"""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from _common import median_time, print_machine, size_arguments  # noqa: E402

from ewarenet.data.formats.posetrack import read_posetrack_dir  # noqa: E402
from ewarenet.data.skeleton import COCO17_NAMES  # noqa: E402

# mid-hip-relative offsets in body heights (image y down); None = never annotated (the ears)
OFFSETS = np.array([
    (0.02, -0.43), (0.0, -0.38), (0.0, -0.50), (np.nan, np.nan), (np.nan, np.nan),
    (0.12, -0.30), (-0.12, -0.30), (0.14, -0.15), (-0.14, -0.15), (0.15, -0.02), (-0.15, -0.02),
    (0.07, 0.0), (-0.07, 0.0), (0.07, 0.25), (-0.07, 0.25), (0.07, 0.50), (-0.07, 0.50),
])
assert len(OFFSETS) == len(COCO17_NAMES)


def write_video(path: Path, vid: str, n_tracks: int, rng: np.random.Generator) -> int:
    nframes = int(rng.integers(150, 200))
    ids = [int(f"1{vid}{f:04d}") for f in range(nframes)]
    annotations, labelled = [], set()
    for tid in range(n_tracks):
        length = int(rng.integers(30, 151))
        start = int(rng.integers(0, nframes - length + 1))
        height = rng.uniform(80, 700)
        pos = np.array([rng.uniform(0, 1920), rng.uniform(300, 900)])
        vel = rng.normal(0, 1.0, 2) * np.array([1.0, 0.1]) * height / 30
        for f in range(start, start + length):
            xy = pos + vel * (f - start) + OFFSETS * height + rng.normal(0, 2, (17, 2))
            vis = ~np.isnan(xy[:, 0]) & (rng.random(17) > 0.15)
            kp = np.zeros((17, 3))
            kp[vis, :2] = np.round(xy[vis], 2)
            kp[vis, 2] = 1
            x, y = kp[vis, 0], kp[vis, 1]
            labelled.add(f)
            annotations.append({
                "bbox_head": [float(x.min()), float(y.min()), 40.0, 40.0], "keypoints": kp.reshape(-1).tolist(),
                "track_id": tid, "image_id": ids[f],
                "bbox": [float(x.min()), float(y.min()), float(np.ptp(x)), float(np.ptp(y))],
                "scores": [], "category_id": 1, "id": ids[f] * 100 + tid, "iscrowd": False,
                "num_keypoints": int(vis.sum())})
    images = [{"has_no_densepose": True, "is_labeled": f in labelled,
               "file_name": f"images/train/{vid}_mpii_train/{f:06d}.jpg", "nframes": nframes,
               "frame_id": ids[f], "vid_id": vid, "id": ids[f], "width": 1920, "height": 1080,
               "ignore_regions_x": [[100.0, 200.0, 150.0]], "ignore_regions_y": [[50.0, 60.0, 120.0]]}
              for f in range(nframes)]
    path.write_text(json.dumps({"categories": [{"supercategory": "person", "id": 1, "name": "person",
                                                "keypoints": list(COCO17_NAMES)}],
                                "images": images, "annotations": annotations}))
    return len(annotations)


def main() -> None:
    args = size_arguments(__doc__, {"videos": 100, "tracks": 10, "repeats": 3}, {"videos": 3, "tracks": 2, "repeats": 1})
    print_machine(f"numpy {np.__version__}")
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "annotations" / "train"
        root.mkdir(parents=True)
        n = sum(write_video(root / f"{v:06d}_mpii_train.json", f"{v:06d}", args.tracks, rng)
                for v in range(args.videos))
        size = sum(p.stat().st_size for p in root.iterdir()) / 2**20
        print(f"data: {args.videos} files, {n} annotated person-frames, {size:.1f} MiB of JSON")
        res = read_posetrack_dir(tmp, workers=1, progress=False)
        print(f"result: {len(res.records)} records, {sum(r.num_frames for r in res.records)} frames, "
              f"skipped {res.summary()['skipped_by_reason']}")
        for workers in (1, 2):
            t = median_time(lambda: read_posetrack_dir(tmp, workers=workers, progress=False), args.repeats)
            print(f"workers={workers}: {t:.2f} s per read, {n / t:,.0f} annotated person-frames/s "
                  f"(median of {args.repeats})")
        cache = Path(tmp) / "cache"
        t0 = time.perf_counter()
        read_posetrack_dir(tmp, workers=1, progress=False, cache_dir=cache)
        t1 = time.perf_counter()
        read_posetrack_dir(tmp, workers=1, progress=False, cache_dir=cache)
        t2 = time.perf_counter()
        print(f"cache: first call (read + write cache) {t1 - t0:.2f} s, second call (from cache) "
              f"{t2 - t1:.3f} s")


if __name__ == "__main__":
    main()
