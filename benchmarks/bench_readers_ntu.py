"""NTU RGB+D ``.skeleton`` reader throughput on this machine.

    python benchmarks/bench_readers_ntu.py [--files 200] [--frames 100] [--bodies 2] [--workers 2] [--quick]

Writes realistic-size A059/A060-like files (``--frames`` frames of ``--bodies`` walkers, Kinect's
number formatting) to a temporary folder, then prints frames/s for ``parse_skeleton`` and
``read_ntu_file`` (serial, best of ``--repeats``), for ``read_ntu_dir`` with 1 and ``--workers``
processes, and the time of a cold and a second, cached ``read_ntu_dir`` call. A naive
split-and-float parser is timed on the same files for scale. A benchmark, not a test: numbers
depend on the machine, so they are printed, never asserted. ``--quick``: 4 files of 20 frames, one
repeat (for the test that keeps every benchmark running; its numbers mean nothing).
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
from _common import call_times, print_machine, size_arguments  # noqa: E402

from ewarenet.data.formats.ntu import parse_skeleton, read_ntu_dir, read_ntu_file  # noqa: E402

LINE = " ".join(["%.7g"] * 11) + " %d"


def write_corpus(root: Path, n_files: int, n_frames: int, n_bodies: int, seed: int = 0) -> list[Path]:
    rng = np.random.default_rng(seed)
    base = np.array([(0, 0, 0), (0, .28, 0), (0, .52, 0), (0, .66, 0), (-.18, .45, 0), (-.22, .2, 0),
                     (-.24, -.02, 0), (-.25, -.08, 0), (.18, .45, 0), (.22, .2, 0), (.24, -.02, 0),
                     (.25, -.08, 0), (-.08, -.02, 0), (-.09, -.42, 0), (-.09, -.8, 0), (-.09, -.85, -.08),
                     (.08, -.02, 0), (.09, -.42, 0), (.09, -.8, 0), (.09, -.85, -.08), (0, .46, 0),
                     (-.25, -.15, 0), (-.22, -.1, 0), (.25, -.15, 0), (.22, -.1, 0)])
    files = []
    for i in range(n_files):
        t = np.arange(n_frames)[:, None]
        bodies = []
        for b in range(n_bodies):
            start = np.array([rng.uniform(-1.5, 1.5), rng.uniform(-0.1, 0.1), rng.uniform(2.5, 4.0)])
            step = np.array([rng.uniform(-0.03, 0.03), 0, rng.uniform(-0.02, 0.02)])
            xyz = base[None] + (start + step * t)[:, None] + rng.normal(0, 0.01, (n_frames, 25, 3))
            z = xyz[..., 2]
            extra = np.stack([256 + 365 * xyz[..., 0] / z, 212 - 365 * xyz[..., 1] / z,
                              960 + 1060 * xyz[..., 0] / z, 540 - 1060 * xyz[..., 1] / z], -1)
            quat = rng.normal(0, 0.5, (n_frames, 25, 4))
            state = rng.choice([2, 2, 2, 2, 1, 0], (n_frames, 25, 1))
            bodies.append((str(72057594037931101 + 13 * i + b), np.concatenate([xyz, extra, quat, state], -1)))
        lines = [str(n_frames)]
        for f in range(n_frames):
            lines.append(str(n_bodies))
            for bid, rows in bodies:
                lines.append(f"{bid} 0 1 1 1 1 0 0.02764709 0.05745083 2")
                lines.append("25")
                lines.extend(LINE % tuple(r) for r in rows[f])
        path = root / f"S001C00{i % 3 + 1}P{i % 40 + 1:03d}R00{i % 2 + 1}A0{59 + i % 2}.skeleton"
        if path.exists():
            path = path.with_name(path.name.replace("S001", f"S{2 + i // 240:03d}"))
        path.write_text("\n".join(lines) + "\n")
        files.append(path)
    return files


def naive_parse(path: Path) -> int:
    """Split every line and float() every field: the obvious pure-Python reader, for scale."""
    joints = []
    for line in path.read_text().splitlines():
        f = line.split()
        if len(f) == 12:
            joints.append([float(v) for v in f[:3]] + [int(f[11])])
    return len(joints)


def best(fn, repeats: int) -> float:
    return min(call_times(fn, repeats))


def main() -> None:
    args = size_arguments(__doc__, {"files": 200, "frames": 100, "bodies": 2, "workers": 2, "repeats": 3},
                          {"files": 4, "frames": 20, "repeats": 1})

    print_machine(f"numpy {np.__version__}")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "nturgb+d_skeletons"
        root.mkdir()
        t = time.perf_counter()
        files = write_corpus(root, args.files, args.frames, args.bodies)
        mb = sum(f.stat().st_size for f in files) / 1e6
        frames = args.files * args.frames
        print(f"corpus: {args.files} files x {args.frames} frames x {args.bodies} bodies, {mb:.1f} MB "
              f"(written in {time.perf_counter() - t:.1f} s)")

        def rate(name: str, seconds: float) -> None:
            print(f"  {name:<44s} {seconds * 1e3:8.1f} ms  {frames / seconds:>9,.0f} frames/s  "
                  f"{frames * args.bodies / seconds:>9,.0f} body-frames/s  {mb / seconds:6.1f} MB/s  "
                  f"({seconds / args.files * 1e3:.2f} ms/file)")

        for f in files[:5]:  # warm the page cache and numpy
            parse_skeleton(f)
        print("serial, one file at a time (best of %d):" % args.repeats)
        rate("parse_skeleton", best(lambda: [parse_skeleton(f) for f in files], args.repeats))
        rate("read_ntu_file", best(lambda: [read_ntu_file(f) for f in files], args.repeats))
        rate("naive split + float() (reference)", best(lambda: [naive_parse(f) for f in files], 1))

        print("read_ntu_dir, no cache (best of %d):" % args.repeats)
        kw = dict(progress=False, actions=None)
        rate("workers=1", best(lambda: read_ntu_dir(Path(tmp), workers=1, **kw), args.repeats))
        rate(f"workers={args.workers}", best(lambda: read_ntu_dir(Path(tmp), workers=args.workers, **kw),
                                             args.repeats))

        cache = Path(tmp) / "cache"
        t = time.perf_counter()
        first = read_ntu_dir(Path(tmp), workers=args.workers, cache_dir=cache, **kw)
        cold = time.perf_counter() - t
        t = time.perf_counter()
        second = read_ntu_dir(Path(tmp), workers=args.workers, cache_dir=cache, **kw)
        warm = time.perf_counter() - t
        assert len(first.records) == len(second.records)
        size = sum(p.stat().st_size for p in cache.rglob("*") if p.is_file()) / 1e6   # whatever its format
        print(f"read_ntu_dir with cache_dir (workers={args.workers}): first call {cold * 1e3:.0f} ms "
              f"(parse + write a {size:.1f} MB cache), second call {warm * 1e3:.0f} ms "
              f"({len(second.records)} records from the cache)")


if __name__ == "__main__":
    main()
