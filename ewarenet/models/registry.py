"""The forecasting models by name: what ``model.net.name`` selects and what pairing checks list.

A forecaster registers itself in its own file, and that file is all the code a new model needs:
a model configured by one dataclass registers its class with it (the registry fills in the sizes
and the joint count; ``net``'s other keys are the dataclass's fields)::

    @register_forecaster("gru", config=GRUSeq2SeqConfig)
    class GRUSeq2Seq(nn.Module): ...

and any other registers a builder ``(obs_frames, pred_frames, channels, **net) -> nn.Module``::

    @register_forecaster("zero_velocity")
    def build(obs_frames: int, pred_frames: int, channels: int) -> nn.Module:
        return ZeroVelocity(pred_frames)

Every module of this package is imported the first time the registry is read, so a new file is
found without a list to keep in step. A key of ``net`` that the model does not take is an error
that names it.

One forward signature for every forecaster, in the task's normalised coordinates::

    forward(obs (N, T_obs, J, C), mask (N, T_obs, J) bool, emotion (N, 4),
            future: Optional[(N, T_pred, J, C)] = None) -> (N, T_pred, J, C)

``future`` is the teacher signal: in training the true future with each unobserved joint filled
with its last observed position, None in validation, test and the exported artifacts. A model
that does not use it ignores it.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
from pathlib import Path
from typing import Callable, Dict, List, Mapping, NamedTuple, Optional, Tuple

from torch import nn

from ewarenet.data.skeleton import NUM_JOINTS

Builder = Callable[..., nn.Module]

# the task's sizes, passed to every builder; ``net`` may not set them
SIZES = ("obs_frames", "pred_frames", "channels")


class _Entry(NamedTuple):
    build: Builder
    arguments: Optional[Tuple[str, ...]]      # the keys ``net`` may hold; None: the builder checks them
    where: str                                # module.name of what registered, for messages


_FORECASTERS: Dict[str, _Entry] = {}
_discovered = False


def register_forecaster(name: str, config: Optional[type] = None) -> Callable:
    """Decorator: a model class taking one ``config`` dataclass, or (``config`` None) a builder
    ``(obs_frames, pred_frames, channels, **net) -> nn.Module``, is forecaster ``name``."""
    def add(obj):
        entry = _config_entry(obj, config) if config is not None else _builder_entry(obj)
        old = _FORECASTERS.get(name)
        if old is not None and old.where != entry.where:
            raise ValueError(f"forecaster {name!r} is registered twice: by {old.where} and by {entry.where}")
        _FORECASTERS[name] = entry
        return obj
    return add


def forecasting_models() -> List[str]:
    """The registered forecaster names (``model.net.name`` values), sorted."""
    discover_models()
    return sorted(_FORECASTERS)


def build_forecaster(net: Mapping, obs_frames: int, pred_frames: int, channels: int) -> nn.Module:
    """The forecaster ``net["name"]``, built with the task's sizes and the other keys of ``net``."""
    spec = dict(net)
    name = spec.pop("name", None)
    entry = lookup(_FORECASTERS, name, "forecasting model")
    bad = [k for k in spec if k in SIZES or (entry.arguments is not None and k not in entry.arguments)]
    if bad:
        takes = ("what its builder takes" if entry.arguments is None
                 else ", ".join(entry.arguments) or "nothing but name")
        raise ValueError(f"forecaster {name!r} ({entry.where}) takes no " + ", ".join(f"net.{k}" for k in bad)
                         + f"; net may hold: {takes}" + (f" (the sizes {', '.join(SIZES)} are the task's)"
                                                         if set(bad) & set(SIZES) else ""))
    return entry.build(obs_frames, pred_frames, channels, **spec)


def _builder_entry(build: Builder) -> _Entry:
    params = inspect.signature(build).parameters
    if any(p.kind is p.VAR_KEYWORD for p in params.values()):
        arguments = None
    else:
        arguments = tuple(k for k in params if k not in SIZES)
    return _Entry(build, arguments, f"{build.__module__}.{build.__qualname__}")


def _config_entry(cls: type, config: type) -> _Entry:
    def build(obs_frames: int, pred_frames: int, channels: int, **net) -> nn.Module:
        return cls(config(obs_frames=obs_frames, pred_frames=pred_frames, channels=channels, joints=NUM_JOINTS, **net))

    fixed = (*SIZES, "joints")
    arguments = tuple(f.name for f in dataclasses.fields(config) if f.name not in fixed)
    return _Entry(build, arguments, f"{cls.__module__}.{cls.__qualname__}")


def lookup(table: Mapping, name, kind: str):
    """``table[name]`` once every model file has registered; an unknown name lists the registered ones."""
    discover_models()
    if name not in table:
        raise ValueError(f"net.name={name!r} is not a registered {kind}; registered: {', '.join(sorted(table))}")
    return table[name]


def discover_models() -> None:
    """Import every module of ``ewarenet.models`` once, so each model file's decorator has run
    (forecasters and emotion models alike)."""
    global _discovered
    if _discovered:
        return
    # every module beside this one, found on disk: importing the package itself from here would be a circle
    for info in pkgutil.iter_modules([str(Path(__file__).parent)]):
        importlib.import_module(f"{__package__}.{info.name}")
    _discovered = True


@dataclasses.dataclass
class ForecasterSizes:
    """The fields every forecaster's config dataclass starts with (subclass it); the registry fills
    them in from the task. Subclasses that define ``__post_init__`` call ``super().__post_init__()``."""
    joints: int = 16
    channels: int = 3
    obs_frames: int = 30
    pred_frames: int = 30

    def __post_init__(self):
        if min(self.joints, self.channels, self.obs_frames, self.pred_frames) < 1:
            raise ValueError(f"joints, channels, obs_frames and pred_frames must be >= 1, got {self.joints}, "
                             f"{self.channels}, {self.obs_frames}, {self.pred_frames}")


def keep_sizes(module: nn.Module, cfg: ForecasterSizes) -> None:
    """Store a forecaster's config and the task's sizes on it (``cfg``, ``joints``, ``channels``,
    ``obs_frames``, ``pred_frames``): what every forecaster's ``__init__`` starts with."""
    module.cfg = cfg
    module.joints, module.channels = cfg.joints, cfg.channels
    module.obs_frames, module.pred_frames = cfg.obs_frames, cfg.pred_frames


def num_parameters(module: nn.Module, trainable_only: bool = True) -> int:
    return sum(p.numel() for p in module.parameters() if p.requires_grad or not trainable_only)
