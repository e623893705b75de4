"""TorchScript artifacts with manifests: what downstream consumers load with ``torch.jit.load`` alone.

An artifact is ``<name>.pt`` (TorchScript, with the manifest embedded as the extra file
``manifest.json``) plus the same manifest beside it as ``manifest.json`` for humans and tools.
"""
from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path
from typing import Tuple

import torch
from torch import nn

import ewarenet
from ewarenet.embedding import DEGREES_PER_GROUP, NUM_VIEW_GROUPS
from ewarenet.models.ecn import EmotionNet, split_probabilities
from ewarenet.skeleton import EMOTIONS, JOINTS, NUM_JOINTS, PARENTS

MANIFEST_FORMAT = 1


class EmotionArtifact(nn.Module):
    """Raw gaits ``(N, T, 16, 3)`` -> (emotion probabilities ``(N, 4)``, view-group probabilities ``(N, 4)``).

    Validates its input and raises a readable RuntimeError instead of failing deep inside a conv."""

    def __init__(self, net: EmotionNet):
        super().__init__()
        self.net = net

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        if gaits.dim() != 4 or gaits.size(2) != 16 or gaits.size(3) != 3:
            raise RuntimeError("ecn.pt expects gaits of shape (N, T, 16, 3) (16 canonical joints, xyz), got "
                               + str(list(gaits.shape)))
        if gaits.size(0) < 1 or gaits.size(1) < 1:
            raise RuntimeError("ecn.pt needs at least one gait of at least one frame, got " + str(list(gaits.shape)))
        if not bool(torch.isfinite(gaits).all()):
            raise RuntimeError("ecn.pt: gaits contain NaN or inf coordinates; fill or drop unobserved joints first")
        return split_probabilities(self.net(gaits.float()))


def emotion_manifest(net: EmotionNet, *, fps: float | None, extra: dict | None = None) -> dict:
    return {
        "artifact": "ecn",
        "manifest_format": MANIFEST_FORMAT,
        "package": "ewarenet", "package_version": ewarenet.__version__, "torch_version": torch.__version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "inputs": {"gaits": {"shape": ["N", "T", NUM_JOINTS, 3], "dtype": "float32",
                             "layout": "batch, frames, joints (canonical order), xyz; y up",
                             "frames": "any T >= 1; looped (shorter) or centre-cropped (longer) to gait_length"}},
        "outputs": [{"name": "emotion_probs", "shape": ["N", len(EMOTIONS)], "order": list(EMOTIONS)},
                    {"name": "view_group_probs", "shape": ["N", NUM_VIEW_GROUPS],
                     "meaning": f"group g covers headings [{DEGREES_PER_GROUP:g} g, {DEGREES_PER_GROUP:g} (g + 1)) "
                                "degrees; heading 0 faces -z, positive turns counter-clockwise about +y"}],
        "skeleton": {"joints": list(JOINTS), "parents": list(PARENTS)},
        "emotions": list(EMOTIONS),
        "image_size": list(net.image_size), "gait_length": net.gait_length, "center_root": net.center_root,
        "fps": fps,
        **(extra or {}),
    }


def save_artifact(module: nn.Module, manifest: dict, out_dir: str | Path, name: str) -> Path:
    """Script ``module`` and write ``<out_dir>/<name>.pt`` and ``<out_dir>/manifest.json``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scripted = torch.jit.script(module.eval())
    text = json.dumps(manifest, indent=1)
    path = out / f"{name}.pt"
    torch.jit.save(scripted, str(path), _extra_files={"manifest.json": text})
    (out / "manifest.json").write_text(text)
    return path


def export_emotion_net(net: EmotionNet, out_dir: str | Path, *, fps: float | None, extra: dict | None = None) -> Path:
    net = net.cpu().eval()
    return save_artifact(EmotionArtifact(net), emotion_manifest(net, fps=fps, extra=extra), out_dir, "ecn")


def load_artifact(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """Load a ``.pt`` artifact and its embedded manifest - torch and json only, as consumers do."""
    files = {"manifest.json": ""}
    module = torch.jit.load(str(path), map_location="cpu", _extra_files=files)
    return module.eval(), json.loads(files["manifest.json"] or "{}")
