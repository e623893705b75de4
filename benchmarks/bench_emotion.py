"""Gait-to-image throughput and Emotion Context Network latency on this machine.

    python benchmarks/bench_emotion.py [--repeats 20]

Prints gaits/s for the embedding (75 frames -> 244 x 244 and -> the CPU size 32 x 32; the torch
path used everywhere, and the OpenCV reference one gait at a time) and the ECN forward latency per
image (median, eager, inference mode) for the paper-size and the CPU-size network. A benchmark,
not a test: numbers depend on the machine, so they are printed, never asserted.
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import torch  # noqa: E402

from ewarenet.embedding import gait_to_image, gait_to_image_cv2  # noqa: E402
from ewarenet.models.ecn import ECN, ECNConfig  # noqa: E402

CPU_NET = dict(image_size=[32, 32], channels=[8, 16, 8], padding=1, head="pooled")   # conf/model/ecn_cpu.yaml


def timed(fn, repeats: int, warmup: int = 2) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def _interpolate_embedding(gaits: torch.Tensor, size) -> torch.Tensor:
    """The same embedding resized with F.interpolate, the obvious alternative, for comparison."""
    x = gaits - gaits[:, :, :1]
    x = x.permute(0, 3, 1, 2)
    hi, lo = x.amax(dim=(2, 3), keepdim=True), x.amin(dim=(2, 3), keepdim=True)
    img = (hi - x) * (255.0 / (hi - lo))
    return torch.nn.functional.interpolate(img, size=tuple(size), mode="bilinear", align_corners=False)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    torch.manual_seed(0)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"torch {torch.__version__} ({torch.get_num_threads()} threads)")
    gaits = torch.randn(256, 75, 16, 3)
    one = gaits[0].numpy()
    print("\ngait -> image (75 frames)")
    print(f"{'size':>10} {'ours, batch 256':>16} {'F.interpolate, batch 256':>25} {'OpenCV, one by one':>19}  (gaits/s)")
    for size in ([244, 244], [32, 32]):
        with torch.inference_mode():
            t_batch = timed(lambda: gait_to_image(gaits, size), max(3, args.repeats // 4))
            t_interp = timed(lambda: _interpolate_embedding(gaits, size), max(3, args.repeats // 4))
        t_cv = timed(lambda: gait_to_image_cv2(one, size), args.repeats * 5)
        print(f"{size[0]:>4} x {size[1]:<4} {len(gaits) / t_batch:>16,.0f} {len(gaits) / t_interp:>25,.0f} "
              f"{1 / t_cv:>19,.0f}")

    print("\nECN forward latency per image (median, eager, inference mode)")
    print(f"{'network':>22} {'params':>9} {'batch 1 (ms)':>13} {'batch 64 (ms/img)':>18}")
    for name, kw in (("paper 244 x 244", {}), ("cpu 32 x 32", CPU_NET)):
        cfg = ECNConfig(**kw)
        net = ECN(cfg).eval()
        n_params = sum(p.numel() for p in net.parameters())
        h, w = cfg.image_size
        x1, x64 = torch.rand(1, 3, h, w) * 255, torch.rand(64, 3, h, w) * 255
        with torch.inference_mode():
            t1 = timed(lambda: net(x1), args.repeats)
            t64 = timed(lambda: net(x64), max(3, args.repeats // 5 if h > 100 else args.repeats))
        print(f"{name:>22} {n_params:>9,} {1000 * t1:>13.2f} {1000 * t64 / 64:>18.2f}")


if __name__ == "__main__":
    main()
