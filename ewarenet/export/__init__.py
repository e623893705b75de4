"""The export room: trained plain ``nn.Module``s and their statistics -> artifacts with manifests.

- ``artifacts``: the artifacts' modules (pure-tensor cores and the checking wrappers ``ecn.pt``,
  ``intent.pt``, ``forecaster.pt`` run);
- ``manifests``: what each artifact's manifest says;
- ``torchscript``: scripting, the export folder's index, parity checks, loading back;
- ``onnx``: the ONNX twins (the ``onnx`` extra);
- ``gait_library``: the synthetic walkers written beside the artifacts as the navigation world's bodies.

May import torch, ``ewarenet.models``, ``ewarenet.data`` and ``ewarenet.contract``; never Lightning,
Hydra or the training room: export takes a plain module, not a LightningModule.
"""
