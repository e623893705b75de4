"""The consumer contract: what a user of the exported artifacts imports (a navigation module, a
robot's ROS node), without the training package. numpy and the standard library only; torch or
onnxruntime are imported by ``load`` when it reads a ``.pt`` or an ``.onnx``.

- ``layouts``: skeleton layouts by name (``LAYOUTS``: canonical16, ntu25, coco17, mediapipe33) and
  ``to_canonical(points, mask, layout)``, their name-to-name maps onto the canonical 16 joints;
- ``manifest``: the artifacts' manifest schema (``MANIFEST_FORMAT``), ``validate_manifest``;
- ``resample``: gaits to an artifact's frame rate, as training resampled them;
- ``gait_image``: ``gait_to_image``, the gait-image embedding (ProxEmo's) in numpy, and ``fit_length``;
- ``gait_file``: the project's ``.npz`` gait format, read without pickle (``read_gait_arrays``), and
  ``DataError``, the error every reader raises (naming the file and the place);
- ``integrity``: what a robot trusts before loading: ``SHA256SUMS`` pins (a ``.pt`` runs code as it
  loads), the newest file among the user's own (``newest_owned``);
- ``text``: ``brief``, a bounded description of any value for error messages;
- ``loader``: ``load(path)`` -> an ``Artifact`` with ``.manifest`` and ``predict`` (numpy in and out).
"""
from ewarenet.contract.gait_image import gait_to_image
from ewarenet.contract.layouts import (CANONICAL16, CANONICAL_JOINTS, CANONICAL_PARENTS, COCO17, LAYOUTS,
                                       MEDIAPIPE33, NTU25, First, Layout, Mean, get_layout, to_canonical)
from ewarenet.contract.loader import Artifact, load
from ewarenet.contract.manifest import (MANIFEST_FORMAT, SCHEMA, parse_manifest, require, validate_index,
                                        validate_manifest)
from ewarenet.contract.resample import resample

__all__ = ["CANONICAL16", "CANONICAL_JOINTS", "CANONICAL_PARENTS", "COCO17", "LAYOUTS", "MEDIAPIPE33", "NTU25",
           "First", "Layout", "Mean", "get_layout", "to_canonical", "Artifact", "load", "MANIFEST_FORMAT",
           "SCHEMA", "parse_manifest", "require", "validate_index", "validate_manifest", "resample", "gait_to_image"]
