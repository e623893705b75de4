"""Latency of the intent model (``intent.pt``) on this machine.

    python benchmarks/bench_intent.py [--repeats 30] [--artifact path/to/intent.pt] [--quick]

For N = 1, 10 and 50 pedestrians: median and p90 latency of the whole intent model (emotion
network + forecaster, 30 observed -> 30 future frames at the CPU default sizes from conf/), eager
vs TorchScript (``intent.pt``) vs ONNX Runtime (``intent.onnx`` through ``ewarenet.contract.load``,
numpy in and out with its input checks; only with the onnx extra installed), side by side; and, for the autoregressive decoder, encoding once with cached keys/values vs
re-running the encoder and the decoder prefix at every step (the Trajectory Transformer's way),
as a ratio measured in the same run. Latency does not depend on the weights, so untrained models
of the configured sizes are timed unless --artifact is given. The models are built from the
composed conf/train.yaml (defaults, as ``python train.py`` builds them), so the benchmark times
what training trains. Printed, never asserted. ``--quick``: one repeat, N = 2 (for the test
that keeps every benchmark running; its numbers mean nothing; ONNX for parallel decoding only).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import tempfile  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402
from _common import call_times, print_machine  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402
from hydra.utils import instantiate  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from ewarenet import contract  # noqa: E402
from ewarenet.export import onnx as export_onnx  # noqa: E402
from ewarenet.export.artifacts import EmotionArtifact, IntentArtifact, IntentCore  # noqa: E402
from ewarenet.export.manifests import intent_manifest  # noqa: E402
from ewarenet.export.torchscript import load_artifact  # noqa: E402


def percentiles(fn, repeats: int, warmup: int = 3) -> tuple[float, float]:
    ts = call_times(fn, repeats, warmup)
    return float(np.median(ts) * 1000), float(np.percentile(ts, 90) * 1000)


def composed(overrides: list[str]):
    """conf/train.yaml composed as ``python train.py <overrides>`` composes it."""
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        return compose("train", overrides=overrides)


def build(decoding: str) -> IntentArtifact:
    """The default pipeline's models, untrained: the forecaster and stage 1's emotion network (the
    ecn block of train.yaml in place of data and model, as train.py's emotion stage runs it)."""
    cfg = composed([f"model.net.decoding={decoding}"])
    stage1 = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
    stage1.data, stage1.model = cfg.ecn.data, cfg.ecn.model
    ecn = EmotionArtifact(instantiate(stage1.model).net)
    task = instantiate(cfg.model)
    f = task.net
    torch.nn.init.normal_(f.head.weight, std=0.02)      # a zero head would make every step identical
    hp = task.hparams
    return IntentArtifact(f, task.norm_mean, task.norm_std, obs_frames=hp.obs_frames, channels=hp.channels,
                          coords="last_frame", emotion_net=ecn).eval()


def manifest_of(m: IntentArtifact) -> dict:
    """intent.pt's manifest for a built (untrained) ``m``, at 30 fps."""
    stats = {"position_mean": m.core.frame.mean.tolist(), "position_std": m.core.frame.std.tolist()}
    return intent_manifest(name="intent", obs_frames=m.obs_frames, pred_frames=m.core.forecaster.pred_frames,
                           channels=m.channels, fps=30.0, coords=m.coords, stats=stats, has_ecn=m.has_ecn,
                           resolution=m.resolution)


def onnx_runner(m: IntentArtifact, out_dir: Path, name: str):
    """``m`` as intent.onnx, loaded with the consumer's loader: a numpy-in, numpy-out callable (None without
    the onnx extra)."""
    if not export_onnx.available():
        return None
    manifest = manifest_of(m)
    core = IntentCore(m.core.forecaster, m.core.frame, m.core.emotion_net.core)      # the ecn without its checks
    path = export_onnx.save_onnx(core, export_onnx._example(2, m.obs_frames, m.channels), ["gaits", "mask"],
                                 [o["name"] for o in manifest["outputs"]], manifest, out_dir, name)
    art = contract.load(path)
    return lambda x: art(x, mask=np.ones(x.shape[:3], bool))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--artifact", type=str, default=None, help="time this intent.pt as well")
    ap.add_argument("--quick", action="store_true", help="smallest settings (a smoke run; numbers mean nothing)")
    args = ap.parse_args()
    sizes, big, warmup = ((2,), 2, 1) if args.quick else ((1, 10, 50), 50, 3)
    repeats = 1 if args.quick else args.repeats
    few = 1 if args.quick else max(5, repeats // 3)
    torch.manual_seed(0)
    print_machine(f"torch {torch.__version__} ({torch.get_num_threads()} threads)")
    models = {d: build(d) for d in ("parallel", "autoregressive")}
    t_obs, c = models["parallel"].obs_frames, models["parallel"].channels
    n_params = sum(p.numel() for p in models["parallel"].core.forecaster.parameters())
    n_ecn = sum(p.numel() for p in models["parallel"].core.emotion_net.parameters())
    t_pred = models["parallel"].core.forecaster.pred_frames
    print(f"forecaster {n_params:,} parameters, emotion network {n_ecn:,}; "
          f"{t_obs} observed -> {t_pred} future frames\n")
    print(f"{'decoding':>15} {'N':>3} {'eager med/p90 (ms)':>20} {'scripted med/p90 (ms)':>23} "
          f"{'onnxruntime med/p90 (ms)':>26}")
    with tempfile.TemporaryDirectory() as tmp:         # exported outside inference mode, which export refuses
        # --quick: the autoregressive graph (its decoder loop unrolled) takes minutes to export on 2 cores
        runners = {name: onnx_runner(m, Path(tmp), name) for name, m in models.items()
                   if not (args.quick and name == "autoregressive")}
    with torch.inference_mode():
        for name, m in models.items():
            s, ort = torch.jit.script(m), runners.get(name)
            for n in sizes:
                x = torch.randn(n, t_obs, 16, c)
                em, ep = percentiles(lambda: m(x), repeats, warmup)
                sm, sp = percentiles(lambda: s(x), repeats, warmup)
                onnx_col = ("skipped (--quick)" if name not in runners else
                            "not installed (pip install -e \".[onnx]\")")
                if ort is not None:
                    xn = x.numpy()
                    om, op = percentiles(lambda: ort(xn), repeats, warmup)
                    onnx_col = f"{om:>11.1f} / {op:<8.1f}"
                print(f"{name:>15} {n:>3} {em:>10.1f} / {ep:<8.1f} {sm:>11.1f} / {sp:<8.1f} {onnx_col}")
        ar = models["autoregressive"].core.forecaster
        x, e = torch.randn(big, t_obs, 16, c), torch.full((big, 4), 0.25)
        mask = torch.ones(big, t_obs, 16, dtype=torch.bool)
        cached, _ = percentiles(lambda: ar(x, mask, e), few, warmup)
        reenc, _ = percentiles(lambda: ar.generate_reencoding(x, mask, e), few, warmup)
        print(f"\nautoregressive forecaster alone, N = {big}: encode once + KV cache {cached:.1f} ms, "
              f"re-encode every step {reenc:.1f} ms: {reenc / cached:.1f}x")
        if args.artifact:
            a, manifest = load_artifact(args.artifact)
            shape = (manifest.get("T_obs", t_obs), 16, manifest.get("C", c))
            twin = Path(args.artifact).with_suffix(".onnx")
            ort = contract.load(twin) if twin.is_file() and export_onnx.available() else None
            for n in sizes:
                x = torch.randn(n, *shape)
                med, p90 = percentiles(lambda: a(x), repeats, warmup)
                print(f"{args.artifact}: N = {n}: {med:.1f} / {p90:.1f} ms")
                if ort is not None:
                    xn, mask = x.numpy(), np.ones(x.shape[:3], bool)
                    med, p90 = percentiles(lambda: ort(xn, mask=mask), repeats, warmup)
                    print(f"{twin} (onnxruntime): N = {n}: {med:.1f} / {p90:.1f} ms")


if __name__ == "__main__":
    main()
