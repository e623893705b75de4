"""The callbacks of a training run (configured in conf/callbacks/) and what train.py reads back from them.

``conf/callbacks/<name>.yaml`` maps a name to each callback's config; train.py instantiates them
with :func:`instantiate_callbacks`. A key left ``???`` there is the run's own value (its identity,
the monitor of its task), which only train.py knows.
"""
from __future__ import annotations

import os
from pathlib import Path

import lightning as L

from ewarenet.training.runs import CHECKPOINT_KEY


class StampRun(L.Callback):
    """Every checkpoint carries its run's identity, which evaluate.py checks against the run directory."""

    def __init__(self, identity: dict):
        self.identity = dict(identity)

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint[CHECKPOINT_KEY] = dict(self.identity)


class StartEpoch(L.Callback):
    """Remembers the epoch training (re)started at: 0 for a fresh run, > 0 after resume."""

    epoch: int | None = None

    def on_train_start(self, trainer, pl_module):
        self.epoch = int(trainer.current_epoch)


def instantiate_callbacks(node, **run_values) -> list[L.Callback]:
    """The callbacks of ``node`` (``cfg.callbacks``) in order, skipping entries set to null; a key left
    ``???`` takes the run's value of that name from ``run_values``."""
    import hydra
    from omegaconf import OmegaConf

    callbacks = []
    for name, spec in (node or {}).items():
        if spec is None:
            continue
        missing = [k for k in spec if OmegaConf.is_missing(spec, k)]
        unknown = [k for k in missing if k not in run_values]
        if unknown:
            raise ValueError(f"callbacks.{name}.{unknown[0]} is ??? but a run fills in only "
                             f"{', '.join(sorted(run_values))}; set it (callbacks.{name}.{unknown[0]}=...)")
        callbacks.append(hydra.utils.instantiate(spec, _convert_="all", **{k: run_values[k] for k in missing}))
    return callbacks


def fit_record(trainer: L.Trainer, run_dir: Path, resume_from: str | None) -> dict:
    """What metrics.json records of a fit: the best checkpoint (paths relative to the run directory),
    its validation score, the epochs trained and where training (re)started."""
    ckpt = trainer.checkpoint_callback
    best = ckpt.best_model_path if ckpt is not None else ""
    start = next((c for c in trainer.callbacks if isinstance(c, StartEpoch)), None)
    return {"best_checkpoint": os.path.relpath(best, run_dir) if best else None,
            "best_val": {ckpt.monitor: float(ckpt.best_model_score)}
            if ckpt is not None and ckpt.best_model_score is not None else {},
            "epochs_trained": int(trainer.current_epoch),
            "resumed_from": os.path.relpath(resume_from, run_dir) if resume_from else None,
            "started_at_epoch": start.epoch if start is not None else None}
