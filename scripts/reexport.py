"""Re-export a finished intent run's artifacts from its best checkpoints with the current code.

    python scripts/reexport.py <run dir> [--out <dir>] [--no-onnx]

A run of ``python train.py`` (the intent pipeline) has ``export/`` (ecn.pt, forecaster.pt,
intent.pt, manifest.json) and, for its emotion stage, ``ecn/``. This writes the same artifacts
again (default ``<run>/reexport/``) from the checkpoints its manifests name, with the manifests'
data facts (coordinates, fps, normalisation, identity) carried over, then checks each new artifact
against the old one on random gaits and prints the largest difference: how an export-side change
(e.g. a faster layout) is shown to keep the outputs. The gait library is written anew (same seed).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torch  # noqa: E402

from ewarenet.export.emotion import export_emotion  # noqa: E402
from ewarenet.export.intent import export_forecaster  # noqa: E402
from ewarenet.export.torchscript import load_artifact  # noqa: E402
from ewarenet.training.tasks.emotion import EmotionTask  # noqa: E402
from ewarenet.training.tasks.forecast import ForecastTask  # noqa: E402

IDENTITY = ("source_checkpoint", "run_id", "config_hash", "seed", "trained_on")


def manifest(export_dir: Path, name: str) -> dict:
    index = export_dir / "manifest.json"
    if not index.is_file():
        raise FileNotFoundError(f"{index}: no artifacts index (is {export_dir.parent} a finished run with export=true?)")
    entries = json.loads(index.read_text())
    if name not in entries:
        raise KeyError(f"{index} lists no {name} (it has {', '.join(entries)})")
    return entries[name]


def checkpoint(run_dir: Path, man: dict) -> Path:
    ckpt = run_dir / man["source_checkpoint"]
    if not ckpt.is_file():
        raise FileNotFoundError(f"{ckpt}: the checkpoint the manifest names is not there")
    return ckpt


def largest_difference(old: Path, new: Path, t_obs: int, channels: int) -> float:
    a, _ = load_artifact(old)
    b, _ = load_artifact(new)
    g = torch.Generator().manual_seed(0)
    x = torch.randn(50, t_obs, 16, channels, generator=g) * 0.3 + torch.tensor([1.0, 0.0, 2.0][:channels])
    extra = (torch.full((50, 4), 0.25),) if old.stem == "forecaster" else ()    # forecaster.pt takes emotion
    with torch.inference_mode():
        ya, yb = a(x, *extra), b(x, *extra)
    ya = ya if isinstance(ya, tuple) else (ya,)
    yb = yb if isinstance(yb, tuple) else (yb,)
    return max(float((p - q).abs().max()) for p, q in zip(ya, yb))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--no-onnx", action="store_true")
    args = ap.parse_args()
    run, out = args.run, args.out or args.run / "reexport"
    old = run / "export"
    intent = manifest(old, "intent.pt")
    ecn_path = None
    if (old / "ecn.pt").is_file():          # intent.pt carries the emotion network beside it
        ecn_man = manifest(old, "ecn.pt")
        stage = run / "ecn" if (run / "ecn" / ecn_man["source_checkpoint"]).is_file() else run
        task = EmotionTask.load_from_checkpoint(str(checkpoint(stage, ecn_man)), map_location="cpu").eval()
        # as train.py lays it out (<run>/ecn/export/ecn.pt, its checkpoints two levels up), so that
        # intent.onnx finds the eager network behind ecn.pt (ewarenet.export.onnx.eager_emotion_net)
        (out / "ecn").mkdir(parents=True, exist_ok=True)
        link = out / "ecn" / "checkpoints"
        if not link.exists():
            link.symlink_to(checkpoint(stage, ecn_man).parent.resolve(), target_is_directory=True)
        record = export_emotion(task.net, out / "ecn" / "export", fps=ecn_man.get("fps"),
                                extra={k: ecn_man[k] for k in IDENTITY if k in ecn_man}, onnx=not args.no_onnx)
        ecn_path = str(record["path"])
        print(f"ecn.pt: max |new - old| {largest_difference(old / 'ecn.pt', record['path'], intent['T_obs'], intent['C']):.3g}")
    task = ForecastTask.load_from_checkpoint(str(checkpoint(run, intent)), map_location="cpu").eval()
    hp = task.hparams
    extra = {"model": intent.get("model", dict(hp.net)), **{k: intent[k] for k in IDENTITY if k in intent}}
    paths = export_forecaster(task.net, task.norm_mean, task.norm_std, out, emotion_source="ecn" if ecn_path else "none",
                              ecn_path=ecn_path, obs_frames=intent["T_obs"], pred_frames=intent["T_pred"],
                              coords=intent["coords"], fps=intent["fps"], stats=intent["normalisation"], extra=extra,
                              onnx=not args.no_onnx)
    for name in ("intent", "forecaster"):
        d = largest_difference(old / f"{name}.pt", paths[name], intent["T_obs"], intent["C"])
        print(f"{name}.pt: max |new - old| {d:.3g}")
    print(f"written: {out}")


if __name__ == "__main__":
    main()
