"""TorchScript artifacts with manifests: what downstream consumers load with ``torch.jit.load`` alone.

An artifact is ``<name>.pt``: TorchScript with its manifest embedded as the extra file
``manifest.json``, so the file alone says what it expects and returns. The export folder's
``manifest.json`` indexes every artifact in it: ``{"ecn.pt": {...}, "intent.pt": {...}}``. Beside the
forecaster's artifacts, ``gait_library.npz`` (``ewarenet.gait_library``) gives the navigation world
walkers to carry; a gait file, not an artifact, so the index does not list it.

Each artifact is a checking wrapper (``EmotionArtifact``, ``IntentArtifact``, ``ForecasterArtifact``:
shapes, NaN, precision, a non-finite result raise a readable error) around a pure-tensor core
(``EmotionCore``, ``IntentCore``, ``ForecasterCore``); the ``.onnx`` twins (``ewarenet.export_onnx``)
hold the same cores, their checks done by the consumer's loader.
"""
from __future__ import annotations

import datetime as _dt
import json
from pathlib import Path
from typing import Optional, Tuple

import torch
from torch import nn

import ewarenet
from ewarenet.embedding import DEGREES_PER_GROUP, NUM_VIEW_GROUPS
from ewarenet.frame import ForecastFrame, working_precision
from ewarenet.models.ecn import split_probabilities
from ewarenet.contract.manifest import MANIFEST_FORMAT   # one definition: what consumers validate against
from ewarenet.skeleton import EMOTIONS, JOINTS, NUM_JOINTS, PARENTS


# float spacing at 1.0: a coordinate x is resolved to about |x| * eps
EPS_FLOAT32 = torch.finfo(torch.float32).eps
EPS_FLOAT64 = torch.finfo(torch.float64).eps
# the coarsest input spacing intent.pt / forecaster.pt accept, as a share of the spread of the
# coordinates the forecaster was trained on (the mean of the normalisation's position_std)
RESOLUTION_SHARE = 0.01


def spacing(x: torch.Tensor) -> float:
    """Float spacing of the largest coordinate in ``x`` in its own dtype (float32 or float64)."""
    # literals: TorchScript can neither call torch.finfo nor close over globals (EPS_FLOAT64, EPS_FLOAT32)
    eps = 2.220446049250313e-16 if x.dtype == torch.float64 else 1.1920928955078125e-07
    return float(x.abs().amax()) * eps


class EmotionCore(nn.Module):
    """The emotion artifact's pure-tensor computation (no checks: what ``ecn.onnx`` holds): gaits
    ``(N, T, 16, C)`` -> (emotion probabilities, view-group probabilities). Each gait is first moved
    to its first frame's root in the input's precision (the embedding's per-sample min-max makes the
    network blind to a constant shift), so world coordinates far from the origin keep their detail
    when the network casts to float32."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.net = net

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        g = working_precision(gaits)
        return split_probabilities(self.net((g - g[:, :1, :1]).float()))


class EmotionArtifact(nn.Module):
    """``ecn.pt``: raw gaits ``(N, T, 16, C)`` -> (emotion probabilities ``(N, 4)``, view-group
    probabilities ``(N, 4)``); float32 or float64 input (see ``EmotionCore``).

    Validates its input and raises a readable RuntimeError instead of failing deep inside a conv."""

    def __init__(self, net: nn.Module):
        super().__init__()
        self.core = EmotionCore(net)
        self.channels = net.in_channels

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        if gaits.dim() != 4 or gaits.size(2) != 16 or gaits.size(3) != self.channels:
            raise RuntimeError("ecn.pt expects gaits of shape (N, T, 16, " + str(self.channels)
                               + ") (16 canonical joints), got " + str(list(gaits.shape)))
        if gaits.size(0) < 1 or gaits.size(1) < 1:
            raise RuntimeError("ecn.pt needs at least one gait of at least one frame, got " + str(list(gaits.shape)))
        if not bool(torch.isfinite(gaits).all()):
            raise RuntimeError("ecn.pt: gaits contain NaN or inf coordinates; fill or drop unobserved joints first")
        emotion, view = self.core(gaits)
        if not bool(torch.isfinite(emotion).all()) or not bool(torch.isfinite(view).all()):
            raise RuntimeError("ecn.pt produced NaN or inf probabilities: coordinates too large for float32 "
                               "(largest " + str(float(gaits.abs().amax())) + "); use metres or pixels")
        return emotion, view


def emotion_manifest(net: nn.Module, *, fps: float | None, extra: dict | None = None) -> dict:
    return {
        "artifact": "ecn",
        "manifest_format": MANIFEST_FORMAT,
        "package": "ewarenet", "package_version": ewarenet.__version__, "torch_version": torch.__version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "C": net.in_channels,
        "inputs": {"gaits": {"shape": ["N", "T", NUM_JOINTS, net.in_channels], "dtype": "float32 or float64",
                             "precision": "each gait is moved to its first root in the input's precision, then "
                                          "cast to float32: float64 keeps world coordinates far from the origin",
                             "layout": "batch, frames, joints (canonical order), " + (
                                 "xyz; y up" if net.in_channels == 3 else "image x, y (y down)"),
                             "frames": "any T >= 1; looped (shorter) or centre-cropped (longer) to gait_length"}},
        "outputs": [{"name": "emotion_probs", "shape": ["N", len(EMOTIONS)], "order": list(EMOTIONS)},
                    {"name": "view_group_probs", "shape": ["N", NUM_VIEW_GROUPS],
                     "meaning": f"group g covers headings [{DEGREES_PER_GROUP:g} g, {DEGREES_PER_GROUP:g} (g + 1)) "
                                "degrees; heading 0 faces -z, positive turns counter-clockwise about +y"}],
        "skeleton": {"joints": list(JOINTS), "parents": list(PARENTS)},
        "emotions": list(EMOTIONS),
        "emotion_model": net.name,
        "image_size": list(net.image_size), "gait_length": net.gait_length, "center_root": net.center_root,
        "fps": fps,
        **(extra or {}),
    }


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
    """Record an artifact's manifest in its folder's ``manifest.json`` under the artifact's file name."""
    index_path = path.parent / "manifest.json"
    index = json.loads(index_path.read_text()) if index_path.is_file() else {}
    index[path.name] = manifest
    index_path.write_text(json.dumps(index, indent=1))


def export_emotion_net(net: nn.Module, out_dir: str | Path, *, fps: float | None, extra: dict | None = None,
                       onnx: bool = True) -> Path:
    """Write ``ecn.pt`` (and, with ``onnx``, ``ecn.onnx`` where the onnx extra is installed)."""
    from ewarenet.export_onnx import export_emotion_onnx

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


def load_artifact(path: str | Path) -> tuple[torch.jit.ScriptModule, dict]:
    """Load a ``.pt`` artifact and its embedded manifest - torch and json only, as consumers do."""
    files = {"manifest.json": ""}
    module = torch.jit.load(str(path), map_location="cpu", _extra_files=files)
    return module.eval(), json.loads(files["manifest.json"] or "{}")


class IntentCore(nn.Module):
    """The intent artifact's pure-tensor computation (no checks: what ``intent.onnx`` and
    ``forecaster.onnx`` hold; ``intent.pt`` and ``forecaster.pt`` wrap it in their checks).

    ``forward(gaits, mask) -> (emotion, view, future)``; ``forecast(gaits, mask, emotion) -> future``.
    The forecaster's coordinate frame and normalisation are ``frame`` (``ewarenet.frame``, as in
    training): the origin is found, subtracted and added back in the input's precision; the
    networks see float32 coordinates relative to it. The emotion network (any module mapping gaits to
    (emotion, view) probabilities) sees the gaits relative to the last observed root."""

    def __init__(self, forecaster: nn.Module, frame: ForecastFrame, emotion_net: nn.Module | None):
        super().__init__()
        self.forecaster, self.frame = forecaster, frame
        self.has_ecn = emotion_net is not None
        self.emotion_net = emotion_net if self.has_ecn else NoEmotion()

    def forecast(self, gaits: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        x, origin = self.frame.encode(gaits, mask)
        return self.frame.decode(self.forecaster(x, mask, emotion), origin)

    def forward(self, gaits: torch.Tensor, mask: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        emotion, view = self.emotion_net(self.frame.emotion_input(gaits, mask))
        return emotion, view, self.forecast(gaits, mask, emotion)


class ForecasterCore(nn.Module):
    """``forecaster.onnx``'s computation: (gaits, mask, emotion) -> future (an IntentCore without its ECN)."""

    def __init__(self, intent: IntentCore):
        super().__init__()
        self.intent = intent

    def forward(self, gaits: torch.Tensor, mask: torch.Tensor, emotion: torch.Tensor) -> torch.Tensor:
        return self.intent.forecast(gaits, mask, emotion)


class IntentArtifact(nn.Module):
    """``intent.pt``: observed gaits ``(N, T_obs, 16, C)`` (+ optional mask ``(N, T_obs, 16)``) ->
    (emotion probabilities ``(N, 4)``, view-group probabilities ``(N, 4)``, future gaits
    ``(N, T_pred, 16, C)``), in the coordinates the gaits were given in.

    Inside (``core``, an ``IntentCore``): the emotion network (``ecn.pt``'s, or any module mapping
    gaits to (emotion, view) probabilities) when there is one for these coordinates, the
    forecaster's coordinate frame with its normalisation (``ewarenet.frame``, as in training) and
    the forecaster. Without an emotion network (``emotion_net=None``, e.g. 2D data) emotion and view
    are uniform and the forecaster gets a uniform emotion.

    Precision: float64 gaits give a float64 future, any other dtype a float32 one. The origin of the
    forecaster's frame (the last observed root) is found and subtracted in the input's precision and
    added back to the future in it; only the relative coordinates are cast to float32 for the
    networks, so a walker 10^6 m from the world origin is forecast as well as one at the origin
    (pass float64 there: float32 itself resolves 10^6 m only to 6 cm). Input whose float spacing is
    coarser than 1 % of the trained coordinates' spread (e.g. float32 beyond a few km, float64 near
    10^13 m), and a non-finite result, are errors, not silent garbage.
    """

    def __init__(self, forecaster: nn.Module, norm_mean: torch.Tensor, norm_std: torch.Tensor, *,
                 obs_frames: int, channels: int, coords: str, emotion_net: nn.Module | None):
        super().__init__()
        self.core = IntentCore(forecaster, ForecastFrame(coords, norm_mean, norm_std), emotion_net)
        self.resolution = RESOLUTION_SHARE * float(norm_std.float().mean())
        self.obs_frames, self.channels = int(obs_frames), int(channels)
        self.coords = coords
        self.has_ecn = emotion_net is not None

    def _check(self, gaits: torch.Tensor, mask: Optional[torch.Tensor]) -> torch.Tensor:
        if gaits.dim() != 4 or gaits.size(2) != 16 or gaits.size(3) != self.channels:
            raise RuntimeError("expected observed gaits of shape (N, T_obs, 16, " + str(self.channels) + "), got "
                               + str(list(gaits.shape)))
        if gaits.size(1) != self.obs_frames:
            raise RuntimeError("this model observes exactly T_obs = " + str(self.obs_frames) + " frames, got "
                               + str(gaits.size(1)) + "; pass the last " + str(self.obs_frames) + " frames")
        if gaits.size(0) < 1:
            raise RuntimeError("need at least one pedestrian")
        if mask is None:
            m = torch.ones(gaits.shape[:3], dtype=torch.bool, device=gaits.device)
            if not bool(torch.isfinite(gaits).all()):
                raise RuntimeError("gaits contain NaN or inf; pass a mask marking unobserved joints False")
        else:
            if list(mask.shape) != list(gaits.shape[:3]):
                raise RuntimeError("mask must have shape " + str(list(gaits.shape[:3])) + ", got " + str(list(mask.shape)))
            m = mask.to(torch.bool)
        finite = torch.isfinite(gaits).all(-1)
        if bool((m & ~finite).any()):
            raise RuntimeError("observed joints contain NaN or inf; mark unobserved joints False in the mask")
        if not bool(m.any(2).any(1).all()):
            raise RuntimeError("a pedestrian has no observed joint in any frame")
        if self.coords != "global" and not bool(m[:, :, 0].any(1).all()):
            raise RuntimeError("a pedestrian's root (joint 0) is unobserved in every frame; the forecaster's "
                               "coordinates are relative to it")
        g = ForecastFrame.observed(gaits, m)
        self._check_resolution(g, "the observed gaits", "subtract a local origin first" if gaits.dtype == torch.float64
                               else "pass float64 gaits (or subtract a local origin first)")
        if self.coords == "global":             # the network sees the coordinates themselves, in float32
            self._check_resolution(g.float(), "the coordinates the forecaster sees (coords=global: the input "
                                   "itself, in float32)", "subtract a local origin first")
        return m

    def _check_resolution(self, x: torch.Tensor, what: str, fix: str) -> None:
        """Refuse coordinates too large for their precision: past this they round to meaningless values."""
        step = spacing(x)
        if step > self.resolution:
            raise RuntimeError(what + " reach |x| = " + str(float(x.abs().amax())) + ", where "
                               + ("float64" if x.dtype == torch.float64 else "float32") + " resolves coordinates "
                               "only to " + str(step) + "; this model needs " + str(self.resolution)
                               + " (1 % of its training coordinates' spread): " + fix)

    @staticmethod
    def _check_future(future: torch.Tensor, gaits: torch.Tensor) -> torch.Tensor:
        if not bool(torch.isfinite(future).all()):
            raise RuntimeError("the forecaster produced NaN or inf (largest input coordinate "
                               + str(float(working_precision(gaits).abs().amax())) + "); check the input's units and scale")
        return future

    def forward(self, gaits: torch.Tensor, mask: Optional[torch.Tensor] = None
                ) -> Tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        m = self._check(gaits, mask)
        emotion, view, future = self.core(gaits, m)
        return emotion, view, self._check_future(future, gaits)


class ForecasterArtifact(nn.Module):
    """``forecaster.pt``: observed gaits + emotion probabilities (+ optional mask) -> future gaits."""

    def __init__(self, intent: IntentArtifact):
        super().__init__()
        self.intent = intent

    def forward(self, gaits: torch.Tensor, emotion: torch.Tensor, mask: Optional[torch.Tensor] = None) -> torch.Tensor:
        m = self.intent._check(gaits, mask)
        if emotion.dim() != 2 or emotion.size(0) != gaits.size(0) or emotion.size(1) != 4:
            raise RuntimeError("emotion must be (N, 4) probabilities in the manifest's order, got " + str(list(emotion.shape)))
        if not bool(torch.isfinite(emotion).all()) or bool((emotion < 0).any()) or \
                bool(((emotion.sum(1) - 1.0).abs() > 1e-3).any()):
            raise RuntimeError("emotion must hold probabilities: finite, >= 0, each row summing to 1")
        return self.intent._check_future(self.intent.core.forecast(gaits, m, emotion.float()), gaits)


class NoEmotion(nn.Module):
    """Stands in for the emotion network where there is none: uniform emotion and view."""

    def forward(self, gaits: torch.Tensor) -> Tuple[torch.Tensor, torch.Tensor]:
        u = torch.full((gaits.size(0), 4), 0.25, device=gaits.device)
        return u, u


def precision_contract(resolution: float, coords: str) -> dict:
    """The manifest's account of what IntentArtifact does with the input's dtype (see its docstring)."""
    bound64 = resolution / (EPS_FLOAT32 if coords == "global" else EPS_FLOAT64)
    return {"future_dtype": "float64 for float64 gaits, else float32",
            "origin": "found, subtracted and added back in the input's precision; the networks see float32 "
                      "coordinates relative to it" + (" (coords=global: the coordinates themselves)"
                                                      if coords == "global" else ""),
            "resolution": resolution,
            "max_abs_coordinate": {"float32": resolution / EPS_FLOAT32, "float64": bound64},
            "errors": "coordinates whose float spacing exceeds the resolution (1 % of the mean position_std), "
                      "NaN or inf in observed joints, and a NaN or inf future raise RuntimeError"}


def intent_manifest(*, name: str, obs_frames: int, pred_frames: int, channels: int, fps: float, coords: str,
                    stats: dict, has_ecn: bool, resolution: float, extra: dict | None = None) -> dict:
    unit = "metres, y up" if channels == 3 else "image pixels, y down"
    inputs = {"gaits": {"shape": ["N", obs_frames, NUM_JOINTS, channels], "dtype": "float32 or float64",
                        "units": unit, "layout": "batch, frames (oldest first), joints (canonical order), coordinates",
                        "precision": precision_contract(resolution, coords)},
              "mask": {"shape": ["N", obs_frames, NUM_JOINTS], "dtype": "bool", "optional": True,
                       "meaning": "True where observed; unobserved joints may hold anything"}}
    if name == "forecaster":
        inputs["emotion"] = {"shape": ["N", 4], "order": list(EMOTIONS)}
        outputs = [{"name": "future", "shape": ["N", pred_frames, NUM_JOINTS, channels]}]
    else:
        outputs = [{"name": "emotion_probs", "shape": ["N", 4], "order": list(EMOTIONS),
                    "note": None if has_ecn else "uniform: no emotion network for these coordinates"},
                   {"name": "view_group_probs", "shape": ["N", 4]},
                   {"name": "future", "shape": ["N", pred_frames, NUM_JOINTS, channels],
                    "meaning": "predicted future gaits, same coordinates as the input" if coords != "root_relative"
                    else "predicted future poses (trained root-relative, so no trajectory), placed at the last "
                         "observed root position"}]
    return {"artifact": name, "manifest_format": MANIFEST_FORMAT, "package": "ewarenet",
            "package_version": ewarenet.__version__, "torch_version": torch.__version__,
            "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "T_obs": obs_frames, "T_pred": pred_frames, "fps": fps, "C": channels, "coords": coords,
            "inputs": inputs, "outputs": outputs,
            "skeleton": {"joints": list(JOINTS), "parents": list(PARENTS)}, "emotions": list(EMOTIONS),
            "normalisation": stats, **(extra or {})}


def export_intent(forecaster: nn.Module, norm_mean: torch.Tensor, norm_std: torch.Tensor, out_dir: str | Path, *,
                  obs_frames: int, pred_frames: int, coords: str, fps: float, stats: dict,
                  emotion_net: nn.Module | None, extra: dict | None = None, onnx: bool = True) -> dict[str, Path]:
    """Write ``forecaster.pt`` and ``intent.pt`` for a trained forecasting model, which sees coordinates
    normalised by ``norm_mean`` / ``norm_std`` (16 x C); ``stats`` is that normalisation's record. With
    ``onnx``, also their ``.onnx`` where the onnx extra is installed (``intent.onnx`` only with an eager
    ``emotion_net`` or none; see ``ewarenet.export_onnx``). Returns the paths: ``forecaster``, ``intent``, ``*_onnx``."""
    channels = int(norm_mean.shape[-1])
    intent = IntentArtifact(forecaster.cpu().eval(), norm_mean.cpu(), norm_std.cpu(), obs_frames=obs_frames,
                            channels=channels, coords=coords, emotion_net=emotion_net)
    common = dict(obs_frames=obs_frames, pred_frames=pred_frames, channels=channels, fps=fps,
                  coords=coords, stats=stats, has_ecn=intent.has_ecn, resolution=intent.resolution, extra=extra)
    manifests = {name: intent_manifest(name=name, **common) for name in ("forecaster", "intent")}
    paths = {"forecaster": save_artifact(ForecasterArtifact(intent), manifests["forecaster"], out_dir, "forecaster"),
             "intent": save_artifact(intent, manifests["intent"], out_dir, "intent")}
    if not onnx:
        return paths
    from ewarenet.export_onnx import export_intent_onnx

    # the ONNX graphs hold the pure-tensor core (no raise); an eager ecn's checks are left to the loader too
    unchecked = emotion_net.core if isinstance(emotion_net, EmotionArtifact) else emotion_net
    onnx_paths = export_intent_onnx(IntentCore(intent.core.forecaster, intent.core.frame, unchecked), manifests, out_dir)
    return {**paths, **{f"{name}_onnx": p for name, p in onnx_paths.items()}}


def deploys_emotion_net(emotion_source: str, ecn_path: str | None) -> bool:
    """Whether intent.pt carries an emotion network: the gate was trained on the ECN's output (ecn),
    or on labels that the ECN stands in for once deployed (labels + an existing ecn_path). With
    neither, intent.pt reports uniform emotion (its manifest says so)."""
    return emotion_source == "ecn" or (emotion_source == "labels" and bool(ecn_path) and Path(ecn_path).is_file())


def copy_emotion_net(ecn_path: str | Path, out_dir: str | Path, channels: int) -> nn.Module:
    """Load the emotion network a forecaster's gate reads and place it beside the forecaster's
    artifacts as ``ecn.pt`` (with its manifest in the index): the module intent.pt embeds."""
    import shutil

    emotion_net, manifest = load_artifact(ecn_path)
    if manifest.get("C", 3) != channels:
        raise ValueError(f"{ecn_path} takes C = {manifest.get('C', 3)} coordinates, the forecasting data "
                         f"have C = {channels}; for 2D data train it with data@ecn.data=synthetic_2d")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if Path(ecn_path).resolve() != (out / "ecn.pt").resolve():
        shutil.copy(ecn_path, out / "ecn.pt")
        add_to_index(out / "ecn.pt", manifest)
        beside = Path(ecn_path).with_suffix(".onnx")     # stage 1's ecn.onnx (written with the onnx extra)
        if beside.is_file():
            shutil.copy(beside, out / "ecn.onnx")
            index = json.loads((beside.parent / "manifest.json").read_text())
            add_to_index(out / "ecn.onnx", index.get("ecn.onnx", manifest))
    return emotion_net


def export_forecaster(forecaster: nn.Module, norm_mean: torch.Tensor, norm_std: torch.Tensor, out_dir: str | Path, *,
                      emotion_source: str, ecn_path: str | None, obs_frames: int, pred_frames: int, coords: str,
                      fps: float, stats: dict, extra: dict | None = None, onnx: bool = True) -> dict[str, Path]:
    """A trained forecaster's artifacts: ``forecaster.pt`` and ``intent.pt``, the latter with the
    emotion network its gate reads inside (also copied beside them as ``ecn.pt``); with ``onnx`` and
    the extra installed, their ``.onnx`` twins too. For 3D gaits also ``gait_library.npz``
    (``ewarenet.gait_library``: walkers for the navigation world's bodies, at ``fps``); it is not an
    artifact, so ``manifest.json`` (the artifacts' index) does not list it."""
    from ewarenet.export_onnx import available, eager_emotion_net

    emotion_net = None
    if deploys_emotion_net(emotion_source, ecn_path):
        emotion_net = copy_emotion_net(ecn_path, out_dir, int(norm_mean.shape[-1]))
        if onnx and available():     # intent.onnx can only be traced through the eager network behind ecn.pt
            emotion_net = eager_emotion_net(ecn_path) or emotion_net
    paths = export_intent(forecaster, norm_mean, norm_std, out_dir, obs_frames=obs_frames, pred_frames=pred_frames,
                          coords=coords, fps=fps, stats=stats, emotion_net=emotion_net, extra=extra, onnx=onnx)
    if int(norm_mean.shape[-1]) == 3:       # bodies for the navigation world at the artifact's fps (3D only)
        from ewarenet.gait_library import FILE_NAME, write_gait_library

        paths["gait_library"] = write_gait_library(Path(out_dir) / FILE_NAME, fps, seed=int((extra or {}).get("seed", 0)))
    return paths
