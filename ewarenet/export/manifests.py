"""What each artifact's manifest says: shapes, dtypes, units, order of emotions, the skeleton, fps,
the normalisation and the precision contract. The schema consumers validate against is
``ewarenet.contract.manifest`` (``MANIFEST_FORMAT`` has one definition, there)."""
from __future__ import annotations

import datetime as _dt

import torch
from torch import nn

import ewarenet
from ewarenet.contract.manifest import MANIFEST_FORMAT   # one definition: what consumers validate against
from ewarenet.data.skeleton import EMOTIONS, JOINTS, NUM_JOINTS, PARENTS
from ewarenet.export.artifacts import EPS_FLOAT32, EPS_FLOAT64
from ewarenet.models.embedding import DEGREES_PER_GROUP, NUM_VIEW_GROUPS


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
