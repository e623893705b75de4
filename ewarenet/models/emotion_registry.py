"""The emotion models by name: what ``model.net.name`` selects for an emotion run.

An emotion model registers its class with the dataclass that configures it, in its own file::

    @register_emotion_model("ecn", config=ECNConfig)
    class EmotionNet(nn.Module): ...

``net``'s other keys are the dataclass's fields (a key it lacks is an error naming it). Config
dataclasses start from ``EmotionInput`` (what every emotion model must know about its input).

The interface every emotion model keeps, so that training, ``ecn.pt`` and everything downstream
(the forecaster's gate, ``intent.pt``, consumers) can use any of them:

    forward(gaits (N, T, 16, C) float32) -> logits (N, 16), class = 4 * emotion + view group

with ``T`` any number of frames >= 1 (each model brings gaits to ``gait_length`` itself, e.g. with
``ewarenet.models.embedding.fit_length``) and the gaits moved so that the first frame's root is at the
origin (``ecn.pt`` does that before calling the model). It subclasses ``EmotionModel``, which gives
it the attributes the manifest records: ``gait_length`` (int), ``center_root`` (bool),
``in_channels`` (int) and ``image_size`` (List[int]; empty for models that embed no gait image);
registering adds ``name``.

A model fitted from data rather than by gradient descent (no trainable parameters, e.g. the
heuristic baseline) sets ``fitted_from_data = True`` and has ``fit(gaits, targets)``: the task
calls it once with the whole training split (its views as the data module hands them out) before
the first epoch and stops after that epoch's validation.
"""

# no "from __future__ import annotations" here: TorchScript must read EmotionModel's class
# annotation as a type, not a string, in the subclasses' modules
import dataclasses
from typing import Callable, Dict, List, Mapping, NamedTuple, Sequence

from torch import nn

from ewarenet.models.registry import discover_models, lookup


@dataclasses.dataclass
class EmotionInput:
    """The fields every emotion model's config dataclass starts with (subclass it)."""
    gait_length: int = 75            # frames a gait is looped (shorter) or centre-cropped (longer) to
    center_root: bool = True         # subtract the root joint in every frame (EWalk is root-centred)
    in_channels: int = 3             # 3 = xyz; 2 = image-plane gaits (x, y down)

    def __post_init__(self):
        if self.gait_length < 1 or self.in_channels not in (2, 3):
            raise ValueError(f"gait_length must be >= 1 and in_channels 2 or 3, got {self.gait_length}, "
                             f"{self.in_channels}")


class EmotionModel(nn.Module):
    """Base of every emotion model: holds the interface attributes the manifest records."""

    image_size: List[int]            # typed for TorchScript (an empty list otherwise has no type)

    def __init__(self, cfg: EmotionInput, image_size: Sequence[int] = ()):
        super().__init__()
        self.image_size = [int(s) for s in image_size]
        self.gait_length = int(cfg.gait_length)
        self.center_root = bool(cfg.center_root)
        self.in_channels = int(cfg.in_channels)


class _Entry(NamedTuple):
    cls: type
    config: type
    where: str


_EMOTION_MODELS: Dict[str, _Entry] = {}
DEFAULT = "ecn"     # checkpoints written before the registry name no model: they are ECNs


def register_emotion_model(name: str, config: type) -> Callable:
    """Decorator: a model class taking one ``config`` dataclass (an ``EmotionInput``) is emotion model ``name``."""
    if not (dataclasses.is_dataclass(config) and issubclass(config, EmotionInput)):
        raise TypeError(f"emotion model {name!r}: config must be a dataclass subclassing EmotionInput, got {config}")

    def add(cls: type) -> type:
        where = f"{cls.__module__}.{cls.__qualname__}"
        old = _EMOTION_MODELS.get(name)
        if old is not None and old.where != where:
            raise ValueError(f"emotion model {name!r} is registered twice: by {old.where} and by {where}")
        _EMOTION_MODELS[name] = _Entry(cls, config, where)
        cls.name = name
        return cls
    return add


def emotion_models() -> List[str]:
    """The registered emotion model names (``model.net.name`` values for emotion runs), sorted."""
    discover_models()
    return sorted(_EMOTION_MODELS)


def emotion_config(net: Mapping):
    """The config dataclass of ``net["name"]`` (default ``ecn``) filled from ``net``'s other keys."""
    spec = dict(net)
    name = spec.pop("name", DEFAULT)
    entry = lookup(_EMOTION_MODELS, name, "emotion model")
    fields = [f.name for f in dataclasses.fields(entry.config)]
    bad = [k for k in spec if k not in fields]
    if bad:
        raise ValueError(f"emotion model {name!r} ({entry.where}) takes no " + ", ".join(f"net.{k}" for k in bad)
                         + f"; net may hold: name, {', '.join(fields)}")
    return entry.config(**spec)


def build_emotion_model(net: Mapping) -> nn.Module:
    """The emotion model ``net["name"]`` (default ``ecn``), configured by ``net``'s other keys."""
    name = dict(net).get("name", DEFAULT)
    cfg = emotion_config(net)
    return _EMOTION_MODELS[name].cls(cfg)
