"""Configs written before the package was grouped into rooms (release 0.1 of 2026-12-24 and earlier).

Their ``_target_``s name modules at the top of the package (``ewarenet.formats.ewalk_h5.read_ewalk_dir``,
``ewarenet.datamodules.emotion.EmotionDataModule``, ...). A run directory's ``config.yaml`` keeps
those names, so evaluate.py and train.py upgrade them on load (``upgrade_targets``, logged once per
name); old checkpoints need nothing (their hyper-parameters are plain values, and TorchScript /
ONNX artifacts carry their own code). ``config_hash`` hashes every target in its old form
(``hash_form``), so moving code never changes a run's identity: a run trained before the move and
one trained after it with the same config share a hash, a table row and a resumable stage 1.
"""
from __future__ import annotations

import logging

from omegaconf import DictConfig, ListConfig

log = logging.getLogger(__name__)

# old module -> new module, for every module that moved (longest prefix wins)
MOVED = {
    "ewarenet.skeleton": "ewarenet.data.skeleton",
    "ewarenet.records": "ewarenet.data.records",
    "ewarenet.formats": "ewarenet.data.formats",
    "ewarenet.synthetic": "ewarenet.data.synthetic",
    "ewarenet.capture": "ewarenet.data.capture",
    "ewarenet.affect": "ewarenet.models.affect",
    "ewarenet.embedding": "ewarenet.models.embedding",
    "ewarenet.frame": "ewarenet.models.frame",
    "ewarenet.datamodules": "ewarenet.training.datamodules",
    "ewarenet.tasks": "ewarenet.training.tasks",
    "ewarenet.pipeline": "ewarenet.training.pipeline",
    "ewarenet.callbacks": "ewarenet.training.callbacks",
    "ewarenet.checks": "ewarenet.training.checks",
    "ewarenet.runs": "ewarenet.training.runs",
    "ewarenet.metrics": "ewarenet.training.metrics",
    "ewarenet.plots": "ewarenet.training.plots",
    "ewarenet.emotion_eval": "ewarenet.training.evaluation.emotion",
    "ewarenet.export_onnx": "ewarenet.export.onnx",
    "ewarenet.gait_library": "ewarenet.export.gait_library",
}
_warned: set[str] = set()


def _swap(target: str, table: dict[str, str]) -> str:
    for old in sorted(table, key=len, reverse=True):
        if target == old or target.startswith(old + "."):
            return table[old] + target[len(old):]
    return target


def new_target(target: str) -> str:
    """``target`` with a moved module's old name replaced by its new one (unchanged if it did not move)."""
    return _swap(target, MOVED)


def hash_form(target: str) -> str:
    """The name ``target`` had before the move (what ``config_hash`` hashes)."""
    return _swap(target, {new: old for old, new in MOVED.items()})


def _walk(node, rename, where: str = ""):
    """Apply ``rename(target, place)`` to every ``_target_`` string below ``node``, in place."""
    if isinstance(node, (dict, DictConfig)):
        items = node.items_ex(resolve=False) if isinstance(node, DictConfig) else list(node.items())
        for key, value in items:
            if key == "_target_" and isinstance(value, str):
                node[key] = rename(value, f"{where}{key}")
            elif isinstance(value, (dict, list, DictConfig, ListConfig)):
                _walk(value, rename, f"{where}{key}.")
    elif isinstance(node, (list, ListConfig)):
        for i, item in enumerate(node):
            _walk(item, rename, f"{where}{i}.")
    return node


def upgrade_targets(cfg, source: str = "config"):
    """Rewrite moved ``_target_``s of ``cfg`` (a DictConfig or a plain container) in place; each old
    name is logged once, with ``source`` (the file it came from) and its new name. Returns ``cfg``."""
    def rename(target: str, where: str) -> str:
        new = new_target(target)
        if new != target and target not in _warned:
            _warned.add(target)
            log.warning("%s: %s: %s has moved to %s (read as the new name; update the file to silence this)",
                        source, where, target, new)
        return new

    return _walk(cfg, rename)


def hashed_targets(container: dict) -> dict:
    """A resolved plain config with every ``_target_`` in its pre-move form (``config_hash``'s input)."""
    return _walk(container, lambda target, where: hash_form(target))
