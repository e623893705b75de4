"""Latency of the intent model (``intent.pt``) on this machine.

    python benchmarks/bench_intent.py [--repeats 30] [--artifact path/to/intent.pt]

For N = 1, 10 and 50 pedestrians: median and p90 latency of the whole intent model (emotion
network + forecaster, 30 observed -> 30 future frames at the CPU default sizes from conf/), eager
vs TorchScript; and, for the autoregressive decoder, encoding once with cached keys/values vs
re-running the encoder and the decoder prefix at every step (the Trajectory Transformer's way),
as a ratio measured in the same run. Latency does not depend on the weights, so untrained models
of the configured sizes are timed unless --artifact is given. Printed, never asserted.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from ewarenet.export import EmotionArtifact, IntentArtifact  # noqa: E402
from ewarenet.models.ecn import ECNConfig, EmotionNet  # noqa: E402
from ewarenet.models.forecaster import EmotionForecaster, ForecasterConfig  # noqa: E402


def percentiles(fn, repeats: int) -> tuple[float, float]:
    for _ in range(3):
        fn()
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return float(np.median(ts) * 1000), float(np.percentile(ts, 90) * 1000)


def build(decoding: str) -> IntentArtifact:
    net = OmegaConf.load(ROOT / "conf/model/ecn_cpu.yaml").net
    net.gait_length = 75
    ecn = EmotionArtifact(EmotionNet(ECNConfig(**OmegaConf.to_container(net))))
    spec = OmegaConf.to_container(OmegaConf.load(ROOT / "conf/model/transformer.yaml").model)
    spec.pop("name")
    spec["decoding"] = decoding
    f = EmotionForecaster(ForecasterConfig(obs_frames=30, pred_frames=30, **spec))
    torch.nn.init.normal_(f.head.weight, std=0.02)      # a zero head would make every step identical
    return IntentArtifact(f, torch.zeros(16, 3), torch.ones(16, 3), obs_frames=30, channels=3,
                          coords="last_frame", emotion_net=ecn).eval()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--artifact", type=str, default=None, help="time this intent.pt as well")
    args = ap.parse_args()
    torch.manual_seed(0)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, torch {torch.__version__} "
          f"({torch.get_num_threads()} threads)")
    models = {d: build(d) for d in ("parallel", "autoregressive")}
    n_params = sum(p.numel() for p in models["parallel"].forecaster.parameters())
    n_ecn = sum(p.numel() for p in models["parallel"].emotion_net.parameters())
    print(f"forecaster {n_params:,} parameters, emotion network {n_ecn:,}; 30 observed -> 30 future frames\n")
    print(f"{'decoding':>15} {'N':>3} {'eager med/p90 (ms)':>20} {'scripted med/p90 (ms)':>23}")
    with torch.inference_mode():
        for name, m in models.items():
            s = torch.jit.script(m)
            for n in (1, 10, 50):
                x = torch.randn(n, 30, 16, 3)
                em, ep = percentiles(lambda: m(x), args.repeats)
                sm, sp = percentiles(lambda: s(x), args.repeats)
                print(f"{name:>15} {n:>3} {em:>10.1f} / {ep:<8.1f} {sm:>11.1f} / {sp:<8.1f}")
        ar = models["autoregressive"].forecaster
        x, mask, e = torch.randn(50, 30, 16, 3), torch.ones(50, 30, 16, dtype=torch.bool), torch.full((50, 4), 0.25)
        cached, _ = percentiles(lambda: ar(x, mask, e), max(5, args.repeats // 3))
        reenc, _ = percentiles(lambda: ar.generate_reencoding(x, mask, e), max(5, args.repeats // 3))
        print(f"\nautoregressive forecaster alone, N = 50: encode once + KV cache {cached:.1f} ms, "
              f"re-encode every step {reenc:.1f} ms: {reenc / cached:.1f}x")
        if args.artifact:
            a = torch.jit.load(args.artifact)
            for n in (1, 10, 50):
                med, p90 = percentiles(lambda: a(torch.randn(n, 30, 16, 3)), args.repeats)
                print(f"{args.artifact}: N = {n}: {med:.1f} / {p90:.1f} ms")


if __name__ == "__main__":
    main()
