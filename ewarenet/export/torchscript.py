"""TorchScript artifacts with manifests: what downstream consumers load with ``torch.jit.load`` alone.

An artifact is ``<name>.pt``: TorchScript with its manifest embedded as the extra file
``manifest.json``, so the file alone says what it expects and returns. The export folder's
``manifest.json`` indexes every artifact in it: ``{"ecn.pt": {...}, "intent.pt": {...}}``. Beside the
forecaster's artifacts, ``gait_library.npz`` (``ewarenet.export.gait_library``) gives the navigation
world walkers to carry; a gait file, not an artifact, so the index does not list it. Every artifact
written is pinned in the folder's ``SHA256SUMS`` (``ewarenet.contract.integrity``).
"""
from __future__ import annotations

import json
from pathlib import Path

import torch
from torch import nn

from ewarenet.contract.integrity import record


def save_artifact(module: nn.Module, manifest: dict, out_dir: str | Path, name: str) -> Path:
    """Script ``module``, write ``<out_dir>/<name>.pt`` and add its manifest to ``<out_dir>/manifest.json``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    scripted = torch.jit.script(module.eval())
    path = out / f"{name}.pt"
    torch.jit.save(scripted, str(path), _extra_files={"manifest.json": json.dumps(manifest, indent=1)})
    add_to_index(path, manifest)
    return path


def add_to_index(path: Path, manifest: dict) -> None:
    """Record an artifact's manifest in its folder's ``manifest.json`` under the artifact's file name,
    and pin its content in the folder's ``SHA256SUMS`` (what ``ewarenet.contract.load`` checks
    before it loads a ``.pt``)."""
    index_path = path.parent / "manifest.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {}
    index[path.name] = manifest
    index_path.write_text(json.dumps(index, indent=1))
    record(path)


def load_artifact(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """Load a ``.pt`` artifact and its embedded manifest - torch and json only, as consumers do."""
    files = {"manifest.json": ""}
    module = torch.jit.load(str(path), map_location="cpu", _extra_files=files)
    return module.eval(), json.loads(files["manifest.json"] or "{}")
