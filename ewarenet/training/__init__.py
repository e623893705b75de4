"""The training room: everything Lightning runs, and the scoring of trained runs.

- ``datamodules/``: LightningDataModules (splits by walker / subject, windows, views);
- ``tasks/``: LightningModules wrapping the plain models of ``ewarenet.models`` (losses, metrics,
  logging, each task's export call);
- ``runs``: a run's identity, files and resume rules; ``checks``: train.py's config checks;
  ``pipeline``: the intent pipeline's emotion stage and the export after a fit; ``callbacks``;
- ``metrics`` (forecasting errors), ``plots`` (TensorBoard / table figures);
- ``evaluation/``: re-scoring runs from their files and the tables evaluate.py writes.

May import Lightning, torchmetrics, ``hydra.utils`` (instantiate only: Hydra composes in train.py
and evaluate.py), and the rooms below it: ``export``, ``models``, ``data``, ``contract``.
"""
