"""Where the time of one ``intent.pt`` call goes, stage by stage, on this machine.

    python benchmarks/bench_intent_stages.py --artifact path/to/intent.pt [--n 50] [--repeats 60]
    python benchmarks/bench_intent_stages.py --artifact new/intent.pt --against old/intent.pt

For N pedestrians of T_obs observed frames: the whole call, then its parts, timed one after the
other in every round (so a slow moment of a busy machine hits every stage alike): the input checks
(the whole call minus its core), the emotion network's input frame, the gait images (the
embedding), the emotion network's convolutions, the forecaster's coordinate frame, its encoder, and
its decoder (forecaster minus encoder). Medians and p90 in ms. Then the whole call again, timed in
alternating blocks with ``--against`` (a second intent.pt, e.g. an artifact re-exported with
``scripts/reexport.py`` against the original; with the largest difference of their outputs) and,
with the onnx extra and an ``intent.onnx`` beside the artifact, its ONNX Runtime twin through
``ewarenet.contract.load``: the figures to compare. Printed, never
asserted. ``--quick``: an untrained default-size artifact, N = 2, two rounds (the smoke test's; its
numbers mean nothing).
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import torch  # noqa: E402
from _common import print_machine, size_arguments  # noqa: E402

from ewarenet import contract  # noqa: E402
from ewarenet.export.onnx import available as onnx_available  # noqa: E402
from ewarenet.export.torchscript import load_artifact  # noqa: E402


def stages(a, x: torch.Tensor) -> dict:
    """name -> a no-argument callable, for a scripted intent.pt ``a`` and gaits ``x``."""
    core = a.core
    m = torch.ones(x.shape[:3], dtype=torch.bool)
    out = {"intent.pt (whole call)": lambda: a(x), "core (no input checks)": lambda: core(x, m)}
    ei = core.frame.emotion_input(x, m)
    out["emotion input frame"] = lambda: core.frame.emotion_input(x, m)
    net = getattr(getattr(core.emotion_net, "core", None), "net", None)
    if net is not None and hasattr(net, "embed") and hasattr(net, "ecn"):
        g = ei - ei[:, :1, :1]
        img = net.embed(g)
        out["emotion: gait images"] = lambda: net.embed(g)
        out["emotion: ECN convolutions"] = lambda: net.ecn(img)
    out["emotion network (all)"] = lambda: core.emotion_net(ei)
    e = torch.full((x.shape[0], 4), 0.25)
    xx, _ = core.frame.encode(x, m)
    out["forecaster frame"] = lambda: core.frame.encode(x, m)
    f = core.forecaster
    if hasattr(f, "encode"):
        out["forecaster: encoder"] = lambda: f.encode(xx, m, e)
    out["forecaster (all)"] = lambda: f(xx, m, e)
    return out


def rounds(calls: dict, repeats: int, warmup: int) -> dict:
    import time
    for fn in calls.values():
        for _ in range(warmup):
            fn()
    times = {k: [] for k in calls}
    for _ in range(repeats):
        for k, fn in calls.items():
            t = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t)
    return {k: (float(np.median(v)) * 1e3, float(np.percentile(v, 90)) * 1e3) for k, v in times.items()}


BLOCK = 10


def blocks(calls: dict, repeats: int) -> dict:
    """Median and p90 (ms) of each call, timed in alternating blocks of ``BLOCK`` calls (each block
    after one untimed call): two artifacts compared on the same stretch of a busy machine, without
    the cold-cache cost of switching between them at every call."""
    import time
    times = {k: [] for k in calls}
    for _ in range(max(1, repeats // BLOCK)):
        for k, fn in calls.items():
            fn()
            for _ in range(BLOCK):
                t = time.perf_counter()
                fn()
                times[k].append(time.perf_counter() - t)
    return {k: (float(np.median(v)) * 1e3, float(np.percentile(v, 90)) * 1e3) for k, v in times.items()}


def untrained(tmp: Path) -> Path:
    """The default pipeline's intent.pt, untrained (bench_intent.build), saved to ``tmp``."""
    from bench_intent import build, manifest_of

    from ewarenet.export.torchscript import save_artifact
    m = build("parallel")
    return save_artifact(m, manifest_of(m), tmp, "intent")


def main() -> None:
    args = size_arguments(__doc__, {"n": 50, "repeats": 60, "threads": 0}, {"n": 2, "repeats": 2},
                          artifact={"type": str, "default": None, "help": "the intent.pt to time"},
                          against={"type": str, "default": None, "help": "a second intent.pt timed alongside"})
    if args.threads:
        torch.set_num_threads(args.threads)
    print_machine(f"torch {torch.__version__} ({torch.get_num_threads()} threads)")
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.artifact) if args.artifact else untrained(Path(tmp))
        a, man = load_artifact(path)
        x = torch.randn(args.n, man["T_obs"], 16, man["C"], generator=torch.Generator().manual_seed(0)) * 0.3
        x = x + torch.tensor([1.0, 0.9, 2.0][:man["C"]])
        with torch.inference_mode():
            calls = stages(a, x)
            whole = {str(path): lambda: a(x)}
            if args.against:
                b, _ = load_artifact(args.against)
                diff = max(float((p - q).abs().max()) for p, q in zip(a(x), b(x)))
                whole[args.against] = lambda: b(x)
            onnx = path.with_suffix(".onnx")
            if onnx.is_file() and onnx_available():
                twin, xn, mask = contract.load(onnx), x.numpy(), np.ones(x.shape[:3], bool)
                whole[f"{onnx} (onnxruntime, through ewarenet.contract.load)"] = lambda: twin(xn, mask=mask)
            res = rounds(calls, args.repeats, 1 if args.quick else 3)
            pair = blocks(whole, args.repeats)
    print(f"{path}: N = {args.n}, T_obs = {man['T_obs']}, {args.repeats} rounds\n")
    print(f"{'stage':>48} {'median (ms)':>12} {'p90 (ms)':>10}")
    for k, (med, p90) in res.items():
        print(f"{k:>48} {med:>12.2f} {p90:>10.2f}")
    print(f"\nwhole calls, median / p90, in alternating blocks of {BLOCK} (the same moments of the machine for each;"
          " the rounds above time a stage right after another, which costs the first one a cold cache):")
    for k, (med, p90) in pair.items():
        print(f"  {k}: {med:.2f} / {p90:.2f} ms")
    if args.against:
        print(f"largest |difference| of the outputs (emotion, view, future): {diff:.3g}")
    if not (path.with_suffix(".onnx").is_file() and onnx_available()):
        print("\n(no intent.onnx beside the artifact, or the onnx extra is not installed: no ONNX Runtime row)")


if __name__ == "__main__":
    main()
