"""Gait-to-image throughput and Emotion Context Network latency on this machine.

    python benchmarks/bench_emotion.py [--repeats 20] [--batch 256] [--threads N] [--only embedding|ecn] [--quick]

Prints gaits/s for the embedding (75 frames -> 244 x 244 and -> the CPU size 32 x 32): the torch
path used everywhere (training, evaluation and the exported model, batched), the same with
F.interpolate, and the OpenCV reference one gait at a time, each image dropped before the next
(the allocator hands back the same cache-resident memory) and stacked into a fresh batch (what a
data pipeline would have to hand the network, as the torch columns do). The four are timed
round-robin, so a shared machine's load falls on all alike; torch's threads suffer most from other
processes, so ``--threads 1`` compares the two fairly on a busy machine. Then the ECN forward
latency per image (median, eager, inference mode) for the paper-size and the CPU-size network. A
benchmark, not a test: numbers depend on the machine, so they are printed, never asserted.
``--quick``: one repeat, batches of 4 (for the test that keeps every benchmark running; its
numbers mean nothing).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from _common import median_time, print_machine  # noqa: E402

from ewarenet.models.embedding import gait_to_image, gait_to_image_cv2  # noqa: E402
from ewarenet.models.ecn import ECN, ECNConfig  # noqa: E402

CPU_NET = dict(image_size=[32, 32], channels=[8, 16, 8], padding=1, head="pooled")   # conf/model/ecn_cpu.yaml


def interleaved(fns: dict, rounds: int, warmup: int) -> dict:
    """Median seconds per call of each function, timed round-robin so that the load of a shared
    machine falls on all of them alike."""
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    times: dict = {name: [] for name in fns}
    for _ in range(rounds):
        for name, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - t)
    return {name: statistics.median(ts) for name, ts in times.items()}


def _one_by_one(arrays: list, size) -> None:
    """OpenCV one gait at a time, each image dropped before the next: the allocator hands the same
    cache-resident memory back every time, which no batch for the network can have."""
    for g in arrays:
        gait_to_image_cv2(g, size)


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
    ap.add_argument("--batch", type=int, default=256, help="gaits per embedding batch")
    ap.add_argument("--threads", type=int, default=None,
                    help="torch and OpenCV threads (default: theirs); 1 compares the two fairly on a busy machine")
    ap.add_argument("--only", choices=("embedding", "ecn"), default=None, help="run one of the two parts")
    ap.add_argument("--quick", action="store_true", help="smallest settings (a smoke run; numbers mean nothing)")
    args = ap.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)
        cv2.setNumThreads(args.threads)
    repeats, batch, ecn_batch, warmup = (1, 4, 2, 1) if args.quick else (args.repeats, args.batch, 64, 2)
    rounds = 1 if args.quick else max(3, repeats // 4)
    torch.manual_seed(0)
    print_machine(f"torch {torch.__version__} ({torch.get_num_threads()} threads)",
                  f"OpenCV {cv2.__version__} ({cv2.getNumThreads()} threads)")
    if args.only != "ecn":
        embedding_table(batch, rounds, warmup)
    if args.only != "embedding":
        ecn_table(ecn_batch, repeats, warmup, args.quick)


def embedding_table(batch: int, rounds: int, warmup: int) -> None:
    gaits = torch.randn(batch, 75, 16, 3)
    arrays = list(gaits.numpy())
    print(f"\ngait -> image (75 frames), gaits/s; batches of {batch}")
    print(f"{'size':>10} {'ours, batched':>14} {'F.interpolate':>14} {'OpenCV, one by one':>19} "
          f"{'OpenCV, stacked':>16}")
    for size in ([244, 244], [32, 32]):
        with torch.inference_mode():
            t = interleaved({"ours": lambda: gait_to_image(gaits, size),
                             "interp": lambda: _interpolate_embedding(gaits, size),
                             "one": lambda: _one_by_one(arrays, size),
                             "stacked": lambda: np.stack([gait_to_image_cv2(g, size) for g in arrays])},
                            rounds, warmup)
        print(f"{size[0]:>4} x {size[1]:<4} {batch / t['ours']:>14,.0f} {batch / t['interp']:>14,.0f} "
              f"{batch / t['one']:>19,.0f} {batch / t['stacked']:>16,.0f}")


def ecn_table(ecn_batch: int, repeats: int, warmup: int, quick: bool) -> None:
    print("\nECN forward latency per image (median, eager, inference mode)")
    print(f"{'network':>22} {'params':>9} {'batch 1 (ms)':>13} {f'batch {ecn_batch} (ms/img)':>18}")
    for name, kw in (("paper 244 x 244", {}), ("cpu 32 x 32", CPU_NET)):
        cfg = ECNConfig(**kw)
        net = ECN(cfg).eval()
        n_params = sum(p.numel() for p in net.parameters())
        h, w = cfg.image_size
        x1, xb = torch.rand(1, 3, h, w) * 255, torch.rand(ecn_batch, 3, h, w) * 255
        with torch.inference_mode():
            t1 = median_time(lambda: net(x1), repeats, warmup)
            tb = median_time(lambda: net(xb), 1 if quick else max(3, repeats // 5 if h > 100 else repeats), warmup)
        print(f"{name:>22} {n_params:>9,} {1000 * t1:>13.2f} {1000 * tb / ecn_batch:>18.2f}")


if __name__ == "__main__":
    main()
