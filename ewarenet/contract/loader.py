"""Loading and running an exported artifact: numpy in, numpy out.

``load(path)`` reads ``ecn.pt`` / ``forecaster.pt`` / ``intent.pt`` with ``torch.jit.load`` (only
when its SHA-256 is pinned: a ``.pt`` runs code as it loads, ``ewarenet.contract.integrity``) or an
``.onnx`` with ONNX Runtime. Torch and onnxruntime are imported here, inside the functions, only
when such a file is loaded: importing ``ewarenet.contract`` needs numpy alone.

    art = load("outputs/<run>/export/intent.pt", expect={"C": 3})
    gaits, mask = resample(gaits, mask, camera_fps, art.manifest["fps"])
    out = art.predict(gaits[:, -art.manifest["T_obs"]:], mask=mask[:, -art.manifest["T_obs"]:])
    out["emotion_probs"], out["future"]            # names and order: art.manifest["outputs"]

Inputs are named as in ``manifest["inputs"]`` (``gaits`` first, positionally or by name; the rest
by name), cast to the manifest's ``dtype`` and checked against its ``shape`` (``"N"`` and ``"T"``
are free sizes, the same wherever they appear). Bad input raises ValueError naming the file and
the input; the artifact's own checks (NaN in observed joints, ...) come back as ValueError too.

ONNX (written by ``ewarenet.export.onnx``): the manifest is the model's metadata property
``manifest.json`` (``onnx.helper.set_model_props``), the graph's input names are the manifest's
input names, and its outputs come in the manifest's order. A graph cannot raise, so the ``.pt``'s
own checks are done here in numpy from the manifest, with the ``.pt``'s messages (``check_inputs``,
``check_outputs``); an optional ``mask`` left out means all observed, as for the ``.pt``. Inputs
are cast to the graph's dtypes (float64 gaits keep world coordinates exact) and a float64 output
comes back float32 unless the gaits were float64 (the ``.pt``'s dtype contract).
"""
from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from ewarenet.contract.integrity import read_sums, verify
from ewarenet.contract.manifest import parse_manifest, require

MANIFEST_KEY = "manifest.json"   # the .pt's extra file and the .onnx's metadata property
MAX_MANIFEST_BYTES = 1 << 20     # a manifest is a few kB; a larger one is refused unread


class Artifact:
    """A loaded artifact: ``manifest`` (validated), ``predict(gaits, **inputs) -> {name: array}``
    and ``__call__`` (the same outputs as a tuple, in the manifest's order)."""

    def __init__(self, path: Path, manifest: dict, run):
        self.path, self.manifest, self._run = path, manifest, run
        self.input_names = list(manifest["inputs"])
        self.output_names = [o["name"] for o in manifest["outputs"]]

    def __repr__(self) -> str:
        return f"Artifact({str(self.path)!r}, {self.manifest['artifact']}, inputs={self.input_names})"

    def __call__(self, gaits, **inputs) -> tuple[np.ndarray, ...]:
        return tuple(self.predict(gaits, **inputs).values())

    def predict(self, gaits, **inputs) -> dict[str, np.ndarray]:
        feed = self._feed({"gaits": gaits, **inputs})
        try:
            if self.manifest["artifact"] == "ecn":   # both formats: ecn.pt's own checks do not cover this
                check_emotion_precision(feed["gaits"])
            outputs = self._run(feed)
        except Exception as ex:     # the artifact's own input checks, stated in the consumer's terms
            raise ValueError(f"{self.path.name}: {_message(ex)}") from ex
        if len(outputs) != len(self.output_names):
            raise ValueError(f"{self.path.name}: returned {len(outputs)} outputs, its manifest lists "
                             f"{self.output_names}")
        return dict(zip(self.output_names, outputs))

    def _feed(self, given: dict) -> dict[str, np.ndarray]:
        specs = self.manifest["inputs"]
        unknown = [k for k in given if k not in specs]
        missing = [k for k, s in specs.items() if k not in given and not s.get("optional", False)]
        if unknown or missing:
            raise ValueError(f"{self.path.name} takes inputs {self.input_names} (optional: "
                             f"{[k for k, s in specs.items() if s.get('optional')]}); unknown {unknown}, "
                             f"missing {missing}")
        sizes: dict[str, int] = {}
        feed = {}
        for name, value in given.items():
            if value is None:
                continue
            _check_dtype(self.path, name, value)
            arr = np.ascontiguousarray(value, dtype=_input_dtype(value, specs[name].get("dtype", "float32")))
            shape = specs[name].get("shape")
            if shape is not None and not _fits(arr.shape, shape, sizes):
                raise ValueError(f"{self.path.name}: input {name!r} must have shape {shape} "
                                 f"({', '.join(f'{k} = {v}' for k, v in sizes.items()) or 'free sizes named'}), "
                                 f"got {list(arr.shape)}")
            feed[name] = arr
        return feed


def _check_dtype(path: Path, name: str, value) -> None:
    """Inputs are never cast from another kind: a mask is bool (or integers 0 / 1); gaits and emotions
    are real floating point of at least 32 bits (an int, bool, complex, string or float16 array is
    refused, not cast)."""
    arr = np.asarray(value)
    dtype = arr.dtype
    if name == "mask":
        if dtype != bool and not (dtype.kind in "iu" and np.isin(arr, (0, 1)).all()):
            raise ValueError(f"{path.name}: input 'mask' must be bool (True = observed) or integers 0 / 1, got "
                             f"{dtype}")
    elif dtype.kind != "f" or dtype.itemsize < 4:
        raise ValueError(f"{path.name}: input {name!r} must be real floating point (float32 or float64), got "
                         f"{dtype}; convert it yourself if that is what you mean")


def _input_dtype(value, spec: str) -> str:
    """The dtype an input is fed in. A spec may allow several (``"float32 or float64"``: float64 keeps
    world coordinates far from the origin exact); a value of another dtype is cast to the first."""
    allowed = [d.strip() for d in str(spec).split(" or ")]
    have = getattr(value, "dtype", None)
    return str(have) if have is not None and str(have) in allowed else allowed[0]


def _message(ex: Exception) -> str:
    """The raised message without the runtime's wrapping: TorchScript's error ends with the line
    ``builtins.RuntimeError: message``, after its own traceback."""
    lines = [s.strip() for s in str(ex).splitlines() if s.strip()] or [repr(ex)]
    return lines[-1].split("Error: ", 1)[-1] if lines[-1].startswith("builtins.") else lines[-1]


def _fits(actual: tuple, spec: list, sizes: dict) -> bool:
    """Fixed sizes must match; named sizes ("N") must agree across inputs (bound in ``sizes``)."""
    if len(actual) != len(spec):
        return False
    for a, s in zip(actual, spec):
        if isinstance(s, str):
            if sizes.setdefault(s, a) != a:
                return False
        elif a != s:
            return False
    return True


def load(path: str | Path, *, expect: dict | None = None, providers: list[str] | None = None,
         sha256: str | None = None) -> Artifact:
    """Load an artifact and validate its manifest; ``expect`` (e.g. ``{"C": 3, "T_obs": 30}``)
    fails naming the first field where the artifact does not fit its consumer. ``providers``:
    ONNX Runtime execution providers (default: CPU).

    A ``.pt`` is TorchScript, a program that runs as it loads: it is loaded only if its SHA-256 is
    the one pinned by ``sha256`` or by the ``SHA256SUMS`` beside it (``ewarenet.contract.integrity``),
    and only after its manifest, read from the archive without running it, is valid and fits
    ``expect``. An ``.onnx`` is data; a hash pinned for it (``sha256``, ``SHA256SUMS``) is checked too."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no artifact at {path}")
    if path.suffix == ".pt":
        verify(path, sha256, what="a .pt artifact")
        manifest = parse_manifest(_torchscript_manifest(path), str(path))
        require(manifest, str(path), **(expect or {}))
        return _probed(Artifact(path, manifest, _torchscript(path)))
    if path.suffix != ".onnx":
        raise ValueError(f"{path}: unknown artifact type {path.suffix!r}; expected .pt (TorchScript) or .onnx")
    if sha256 is not None or path.name in read_sums(path.parent):
        verify(path, sha256, what="an .onnx artifact")
    text, run = _onnx(path, providers or ["CPUExecutionProvider"])
    if len(text) > MAX_MANIFEST_BYTES:
        raise ValueError(f"{path}: its manifest.json is {len(text)} characters, more than a manifest holds "
                         f"({MAX_MANIFEST_BYTES}); refusing it")
    manifest = parse_manifest(text, str(path))
    require(manifest, str(path), **(expect or {}))
    return _probed(Artifact(path, manifest, _checked(manifest, run)))


def _probed(art: Artifact) -> Artifact:
    """``art`` after one call on two still, upright gaits: it must return the outputs its manifest
    lists, in their shapes, as float arrays, probabilities as probabilities. An artifact whose
    manifest describes another model is refused at load, not at its first real call."""
    m = art.manifest
    t = m.get("T_obs") or m.get("gait_length") or 30
    gaits = np.zeros((2, int(t), 16, m["C"]), np.float32)
    gaits[..., 1] = np.linspace(0.0, 1.7, 16, dtype=np.float32)        # joints at distinct heights
    inputs = {"emotion": np.full((2, 4), 0.25, np.float32)} if "emotion" in m["inputs"] else {}
    where = f"{art.path}: the artifact does not do what its manifest says"
    try:
        outputs = art.predict(gaits, **inputs)
    except ValueError as ex:
        raise ValueError(f"{where}: a probe call failed ({ex})") from None
    sizes = {"N": 2, "T": int(t)}
    for spec in m["outputs"]:
        out = outputs[spec["name"]]
        shape = [sizes.get(d, d) if isinstance(d, str) else d for d in spec.get("shape", [])]
        if not isinstance(out, np.ndarray) or out.dtype.kind != "f" or (shape and list(out.shape) != shape):
            raise ValueError(f"{where}: output {spec['name']!r} came back {getattr(out, 'dtype', type(out))} "
                             f"{list(getattr(out, 'shape', []))}, the manifest says {shape}")
        if spec["name"].endswith("_probs") and (np.abs(out.sum(1) - 1) > 1e-3).any():
            raise ValueError(f"{where}: output {spec['name']!r} does not hold probabilities (rows sum to "
                             f"{out.sum(1).tolist()})")
    return art


def _torchscript_manifest(path: Path) -> str:
    """The manifest a ``.pt`` carries (its extra file ``manifest.json``), read from the zip archive
    without loading the program; at most ``MAX_MANIFEST_BYTES``."""
    try:
        with zipfile.ZipFile(path) as z:
            names = [n for n in z.namelist() if n.endswith("/extra/" + MANIFEST_KEY)]
            if not names:
                return ""
            size = z.getinfo(names[0]).file_size
            if size > MAX_MANIFEST_BYTES:
                raise ValueError(f"{path}: manifest.json is {size} bytes, more than a manifest holds "
                                 f"({MAX_MANIFEST_BYTES}); refusing to read it")
            return z.read(names[0]).decode("utf-8")
    except (zipfile.BadZipFile, EOFError, UnicodeDecodeError) as ex:
        raise ValueError(f"{path}: not a readable TorchScript archive ({type(ex).__name__}: {ex}); truncated "
                         "or another format?") from None


def _torchscript(path: Path):
    try:
        import torch
    except ImportError:
        raise ImportError(f"{path}: a .pt artifact needs torch (pip install torch), or load its .onnx "
                          "with onnxruntime") from None
    try:
        module = torch.jit.load(str(path), map_location="cpu").eval()
    except RuntimeError as ex:
        raise ValueError(f"{path}: torch could not load this TorchScript archive ({_message(ex)})") from None

    def run(feed: dict[str, np.ndarray]) -> list[np.ndarray]:
        with torch.no_grad():
            out = module(**{k: torch.from_numpy(v) for k, v in feed.items()})
        return [t.numpy() for t in (out if isinstance(out, tuple) else (out,))]

    return run


def _onnx(path: Path, providers: list[str]):
    try:
        import onnxruntime
    except ImportError:
        raise ImportError(f"{path}: an .onnx artifact needs onnxruntime (pip install onnxruntime)") from None
    session = onnxruntime.InferenceSession(str(path), providers=providers)
    graph_inputs = {i.name: _ORT_DTYPES.get(i.type, "float32") for i in session.get_inputs()}

    def run(feed: dict[str, np.ndarray]) -> list[np.ndarray]:
        absent, extra = [k for k in graph_inputs if k not in feed], [k for k in feed if k not in graph_inputs]
        if absent or extra:
            raise ValueError(f"the ONNX graph takes exactly {list(graph_inputs)}; missing {absent}, not inputs of "
                             f"the graph {extra}")
        return session.run(None, {k: feed[k].astype(d, copy=False) for k, d in graph_inputs.items()})

    return session.get_modelmeta().custom_metadata_map.get(MANIFEST_KEY, ""), run


_ORT_DTYPES = {"tensor(float)": "float32", "tensor(double)": "float64", "tensor(bool)": "bool",
               "tensor(int64)": "int64"}


def _checked(manifest: dict, run):
    """An ONNX graph's run with the ``.pt``'s input and output checks around it."""
    def checked(feed: dict[str, np.ndarray]) -> list[np.ndarray]:
        feed = check_inputs(manifest, feed)
        outputs = run(feed)
        check_outputs(manifest, feed["gaits"], outputs)
        if feed["gaits"].dtype != np.float64:        # float32 in, float32 out (as the .pt)
            outputs = [o.astype(np.float32) if o.dtype == np.float64 else o for o in outputs]
        return outputs

    return checked


def _spacing(x: np.ndarray) -> float:
    return float(np.abs(x).max(initial=0.0)) * float(np.finfo(x.dtype).eps)


def _check_resolution(x: np.ndarray, resolution: float, what: str, fix: str) -> None:
    step = _spacing(x)
    if step > resolution:
        raise RuntimeError(f"{what} reach |x| = {float(np.abs(x).max())}, where {x.dtype} resolves coordinates "
                           f"only to {step}; this model needs {resolution} (1 % of its training coordinates' "
                           f"spread): {fix}")


def check_inputs(manifest: dict, feed: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The checks ``ecn.pt`` / ``forecaster.pt`` / ``intent.pt`` do before running, in numpy (for an
    ``.onnx``, whose graph cannot raise); shapes were checked against the manifest already. Returns
    the feed with ``mask`` filled in (all observed) where the graph takes one and it was left out."""
    g = feed["gaits"]
    if g.shape[0] < 1:
        raise RuntimeError("need at least one pedestrian")
    if manifest["artifact"] == "ecn":
        if not np.isfinite(g).all():
            raise RuntimeError("gaits contain NaN or inf coordinates; fill or drop unobserved joints first")
        return feed
    if feed.get("mask") is None:
        if not np.isfinite(g).all():
            raise RuntimeError("gaits contain NaN or inf; pass a mask marking unobserved joints False")
        feed = {**feed, "mask": np.ones(g.shape[:3], bool)}
    m = feed["mask"].astype(bool)
    if (m & ~np.isfinite(g).all(-1)).any():
        raise RuntimeError("observed joints contain NaN or inf; mark unobserved joints False in the mask")
    if not m.any((1, 2)).all():
        raise RuntimeError("a pedestrian has no observed joint in any frame")
    if manifest["coords"] != "global" and not m[:, :, 0].any(1).all():
        raise RuntimeError("a pedestrian's root (joint 0) is unobserved in every frame; the forecaster's "
                           "coordinates are relative to it")
    resolution = manifest["inputs"]["gaits"]["precision"]["resolution"]
    observed = np.where(m[..., None], g, 0)
    _check_resolution(observed, resolution, "the observed gaits", "subtract a local origin first"
                      if g.dtype == np.float64 else "pass float64 gaits (or subtract a local origin first)")
    if manifest["coords"] == "global":
        _check_resolution(observed.astype(np.float32), resolution, "the coordinates the forecaster sees "
                          "(coords=global: the input itself, in float32)", "subtract a local origin first")
    if "emotion" in feed:
        e = feed["emotion"]
        if not np.isfinite(e).all() or (e < 0).any() or (np.abs(e.sum(1) - 1.0) > 1e-3).any():
            raise RuntimeError("emotion must hold probabilities: finite, >= 0, each row summing to 1")
    return feed


def check_emotion_precision(g: np.ndarray) -> None:
    """An emotion model sees each gait relative to its first root (it is blind to a constant shift),
    so what matters is the gait's own extent: coordinates whose float spacing is coarser than 1 % of
    the extent of the gait (the largest over the batch, and at least 1e-6 of a unit) hold no pose
    (float32 at 10^6 m, a coordinate of 1e20) and are an error, not finite garbage."""
    if not np.isfinite(g).all():
        return                      # named by the artifact's own NaN check
    extent = float(np.max(g.max(axis=(1, 2)) - g.min(axis=(1, 2)), initial=0.0))
    step = _spacing(g)
    if step > 0.01 * max(extent, 1e-6):
        raise RuntimeError(f"the gaits reach |x| = {float(np.abs(g).max())}, where {g.dtype} resolves coordinates "
                           f"only to {step}, more than 1 % of the gaits' extent ({extent}): pass float64 or subtract "
                           "a local origin first")


def check_outputs(manifest: dict, gaits: np.ndarray, outputs: list[np.ndarray]) -> None:
    """The ``.pt``'s checks of its result: a NaN or inf output is an error, not silent garbage."""
    if all(np.isfinite(o).all() for o in outputs):
        return
    largest = float(np.abs(gaits).max(initial=0.0))
    if manifest["artifact"] == "ecn":
        raise RuntimeError(f"produced NaN or inf probabilities: coordinates too large for float32 (largest "
                           f"{largest}); use metres or pixels")
    raise RuntimeError(f"the forecaster produced NaN or inf (largest input coordinate {largest}); check the "
                       "input's units and scale")
