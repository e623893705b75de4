"""ONNX artifacts beside the TorchScript ones: ``ecn.onnx``, ``forecaster.onnx``, ``intent.onnx``
(the optional extra ``pip install -e ".[onnx]"``; without it nothing is written and that is logged).

Each graph is the artifact's pure-tensor core (``EmotionCore`` / ``ForecasterCore`` / ``IntentCore``,
exactly what the ``.pt`` runs after its input checks), exported with ``torch.onnx.export(...,
dynamo=True)`` with a dynamic batch size ``N``. An ONNX graph cannot raise, so the ``.pt``'s checks
(shapes, NaN in observed joints, a hidden root, coordinates beyond their precision, a non-finite
result) are done in numpy by the consumer's loader (``ewarenet.contract.load``) from the manifest,
with the ``.pt``'s messages.

Precision: the graph takes float64 gaits (the loader casts float32 input to it exactly) and finds,
subtracts and adds back the origin in float64; the networks run in float32 inside, as in the
``.pt``. The future comes out float64; the loader returns it in the caller's dtype (float32 for
float32 gaits), so the ``.onnx`` keeps the ``.pt``'s dtype contract. ``ecn.onnx`` takes exactly
``gait_length`` frames (its manifest says so): looping shorter and cropping longer gaits are Python
branches on the length, which an exported graph cannot keep for a dynamic length.

The manifest is the model's metadata property ``manifest.json`` (``onnx.helper.set_model_props``)
and joins the export folder's ``manifest.json`` index under the ``.onnx``'s file name.
"""
from __future__ import annotations

import copy
import importlib.util
import io
import json
import logging
import warnings
from contextlib import contextmanager, redirect_stdout
from pathlib import Path

import torch
from torch import nn

from ewarenet.contract.loader import MANIFEST_KEY
from ewarenet.export.artifacts import EmotionCore, ForecasterCore, IntentCore
from ewarenet.export.torchscript import add_to_index, load_artifact
from ewarenet.models.emotion_registry import build_emotion_model

log = logging.getLogger(__name__)

EXTRA = ("onnx", "onnxruntime", "onnxscript")
OPSET = 18


def available() -> bool:
    """Whether the ``onnx`` extra is installed (the writer needs onnx and onnxscript; the checks onnxruntime)."""
    return all(importlib.util.find_spec(m) is not None for m in EXTRA)


def _skipped(what: str, why: str) -> None:
    log.info("not writing %s: %s", what, why)


@contextmanager
def _quiet_logging():
    logging.disable(logging.WARNING)
    try:
        yield
    finally:
        logging.disable(logging.NOTSET)


def save_onnx(core: nn.Module, args: tuple, names: list[str], outputs: list[str], manifest: dict,
              out_dir: str | Path, name: str) -> Path:
    """Export ``core`` (batch dimension 0 of every input dynamic) to ``<out_dir>/<name>.onnx`` with
    ``manifest`` inside, and add it to the folder's index."""
    import onnx

    batch = torch.export.Dim("N", min=1)
    # the exporter's progress lines and its warnings about operators this graph does not use
    with warnings.catch_warnings(), redirect_stdout(io.StringIO()), _quiet_logging():
        warnings.simplefilter("ignore")
        program = torch.onnx.export(core.eval(), args, input_names=names, output_names=outputs, opset_version=OPSET,
                                    dynamic_shapes={k: {0: batch} for k in names}, dynamo=True, verbose=False)
    model = program.model_proto
    onnx.helper.set_model_props(model, {MANIFEST_KEY: json.dumps(manifest, indent=1)})
    path = Path(out_dir) / f"{name}.onnx"
    path.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(model, str(path))
    add_to_index(path, manifest)
    return path


def _example(n: int, t: int, c: int) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    return torch.randn(n, t, 16, c, generator=g, dtype=torch.float64), torch.ones(n, t, 16, dtype=torch.bool)


def export_emotion_onnx(core: EmotionCore, manifest: dict, out_dir: str | Path) -> Path | None:
    """``ecn.onnx`` (gaits ``(N, gait_length, 16, C)`` float64 -> emotion, view probabilities), or None
    (logged) without the extra."""
    if not available():
        return _skipped("ecn.onnx", f"the onnx extra is not installed ({', '.join(EXTRA)})")
    length, c = manifest["gait_length"], manifest["C"]
    manifest = copy.deepcopy(manifest)
    manifest["inputs"]["gaits"]["shape"] = ["N", length, 16, c]
    manifest["inputs"]["gaits"]["frames"] = (f"exactly gait_length = {length} (loop shorter gaits, centre-crop "
                                             "longer ones first: ecn.pt does that itself)")
    return save_onnx(core, _example(2, length, c)[:1], ["gaits"], [o["name"] for o in manifest["outputs"]],
                     manifest, out_dir, "ecn")


def export_intent_onnx(core: IntentCore, manifests: dict[str, dict], out_dir: str | Path) -> dict[str, Path]:
    """``forecaster.onnx`` (gaits, mask, emotion -> future) and, where the emotion network is an eager
    module, ``intent.onnx`` (gaits, mask -> emotion, view, future). Skips (logged) without the extra."""
    if not available():
        _skipped("forecaster.onnx / intent.onnx", f"the onnx extra is not installed ({', '.join(EXTRA)})")
        return {}
    m = manifests["intent"]
    gaits, mask = _example(2, m["T_obs"], m["C"])
    emotion = torch.full((2, 4), 0.25)
    paths = {"forecaster": save_onnx(ForecasterCore(core), (gaits, mask, emotion), ["gaits", "mask", "emotion"],
                                     ["future"], manifests["forecaster"], out_dir, "forecaster")}
    if isinstance(core.emotion_net, torch.jit.ScriptModule):
        _skipped("intent.onnx", "its emotion network is TorchScript (a loaded ecn.pt), which torch.onnx.export "
                 "cannot trace; pass the eager network (ewarenet.export.onnx.eager_emotion_net(ecn_path))")
        return paths
    paths["intent"] = save_onnx(core, (gaits, mask), ["gaits", "mask"], [o["name"] for o in m["outputs"]], m,
                                out_dir, "intent")
    return paths


def eager_emotion_net(ecn_path: str | Path) -> nn.Module | None:
    """The eager emotion network behind an exported ``ecn.pt``: the stage-1 checkpoint its manifest names
    (``source_checkpoint``, relative to the run directory two levels above ``export/ecn.pt``), rebuilt
    from the checkpoint's ``net`` hyper-parameters and its ``net.*`` weights (no LightningModule), as
    an ``EmotionCore``; None (logged) where there is none."""
    path = Path(ecn_path)
    _, manifest = load_artifact(path)
    ckpt = manifest.get("source_checkpoint")
    full = path.resolve().parent.parent / ckpt if ckpt else None
    if full is None or not full.is_file():
        log.info("%s: no source checkpoint beside it (%s); intent.onnx needs the eager emotion network", path, ckpt)
        return None
    return EmotionCore(emotion_net_from_checkpoint(full))


def emotion_net_from_checkpoint(path: str | Path) -> nn.Module:
    """The plain emotion network of an emotion run's checkpoint (weights only: nothing is unpickled)."""
    ckpt = torch.load(str(path), map_location="cpu", weights_only=True)
    net = build_emotion_model(dict(ckpt["hyper_parameters"]["net"]))
    net.load_state_dict({k[len("net."):]: v for k, v in ckpt["state_dict"].items() if k.startswith("net.")})
    return net.eval()
