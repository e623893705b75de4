"""The emotion network's artifact: ``ecn.pt`` (and ``ecn.onnx`` with the onnx extra) from a trained
plain emotion ``nn.Module``, checked against it."""
from __future__ import annotations

from pathlib import Path

import torch
from torch import nn

from ewarenet.export.artifacts import EmotionArtifact
from ewarenet.export.manifests import emotion_manifest
from ewarenet.export.onnx import export_emotion_onnx
from ewarenet.export.torchscript import load_artifact, save_artifact
from ewarenet.models.ecn import split_probabilities


def export_emotion_net(net: nn.Module, out_dir: str | Path, *, fps: float | None, extra: dict | None = None,
                       onnx: bool = True) -> Path:
    """Write ``ecn.pt`` (and, with ``onnx``, ``ecn.onnx`` where the onnx extra is installed)."""
    net = net.cpu().eval()
    artifact, manifest = EmotionArtifact(net), emotion_manifest(net, fps=fps, extra=extra)
    path = save_artifact(artifact, manifest, out_dir, "ecn")
    if onnx:
        export_emotion_onnx(artifact.core, manifest, out_dir)
    return path


def emotion_parity(net: nn.Module, path: str | Path) -> float:
    """Check the exported artifact against the eager network on random gaits; fail loudly on mismatch."""
    module, _ = load_artifact(path)
    gaits = torch.randn(4, 60, 16, net.in_channels, generator=torch.Generator().manual_seed(0))
    with torch.no_grad():       # the artifact hands the model gaits whose first root is at the origin
        eager = split_probabilities(net.eval()(gaits - gaits[:, :1, :1]))
        scripted = module(gaits)
    diff = max(float((a - b).abs().max()) for a, b in zip(eager, scripted))
    if diff > 1e-5:
        raise RuntimeError(f"exported {path} disagrees with the eager model (max abs diff {diff:g})")
    return diff


def export_emotion(net: nn.Module, out_dir: str | Path, *, fps: float | None, extra: dict | None = None,
                   onnx: bool = True) -> dict:
    """``ecn.pt`` of a trained emotion network, checked against it: {"path", "max_abs_diff_vs_eager"}, and
    ``"onnx"``: ``ecn.onnx`` where it was written (``onnx`` and the extra installed)."""
    path = export_emotion_net(net, out_dir, fps=fps, extra=extra, onnx=onnx)
    record = {"path": path, "max_abs_diff_vs_eager": emotion_parity(net, path)}
    if onnx and path.with_suffix(".onnx").is_file():
        record["onnx"] = path.with_suffix(".onnx")
    return record
