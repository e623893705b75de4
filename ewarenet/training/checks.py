"""train.py's checks of a composed config, run before anything is written or trained.

An experiment fits the data and models it names; every key of a ``_target_`` node is an argument of
its target; the data kind is the one the model needs (the options of each kind are read from
``conf/``, so the message lists what is shipped); the forecaster's emotion network takes the
forecasting data's coordinates. Called by the entry point only: it instantiates configs.
"""
from __future__ import annotations

import inspect
from pathlib import Path

import hydra
from omegaconf import DictConfig, OmegaConf

from ewarenet.export.torchscript import load_artifact
from ewarenet.training.legacy import upgrade_targets

# where train.py composes from: the repository's conf/, beside the package
CONF_DIR = Path(__file__).resolve().parents[2] / "conf"


def prepare(cfg: DictConfig, stage: bool = False) -> tuple:
    """Check a composed config and instantiate its data and model: (datamodule, task, whether the
    intent pipeline trains its emotion network first). ``stage``: this is that emotion network
    (checked with its pipeline already)."""
    from ewarenet.training.pipeline import needs_emotion_stage

    if cfg.model.get("ecn_path"):    # absolute, so evaluate.py finds it from any working directory
        cfg.model.ecn_path = str(Path(cfg.model.ecn_path).resolve())
    upgrade_targets(cfg, "the composed config")   # a user's config file written before the rooms
    if not stage:
        check_experiment(cfg)
    check_arguments(cfg, ("data", "model", "trainer"))
    datamodule = hydra.utils.instantiate(cfg.data)
    task = hydra.utils.instantiate(cfg.model)
    check_pairing(datamodule, task, cfg)
    needs_stage_1 = needs_emotion_stage(task)
    if needs_stage_1:
        check_arguments(cfg, ("ecn.data", "ecn.model"))
    check_emotion_channels(cfg, datamodule, task, needs_stage_1)
    return datamodule, task, needs_stage_1


# --- experiments ----------------------------------------------------------------------------------

# experiment_supports keys -> the config groups they name
_GROUPS = {"data": "data", "model": "model", "ecn_data": "data@ecn.data", "ecn_model": "model@ecn.model"}


def _supported(cfg) -> str:
    return f"experiment={cfg.choices.experiment} supports " + "; ".join(
        f"{_GROUPS[g]}={'|'.join(v)}" for g, v in cfg.experiment_supports.items())


def check_experiment(cfg) -> None:
    """An experiment's overrides are written for certain data and models (its ``experiment_supports``):
    with others they would reach a constructor that does not take them."""
    if not cfg.get("experiment_supports"):
        return
    chosen = {"data": cfg.choices.data, "model": cfg.choices.model,
              "ecn_data": cfg.ecn.choices.data, "ecn_model": cfg.ecn.choices.model}
    wrong = [f"{_GROUPS[g]}={chosen[g]}" for g, ok in cfg.experiment_supports.items() if chosen[g] not in ok]
    if wrong:
        raise ValueError(f"experiment={cfg.choices.experiment} does not fit {', '.join(wrong)}: {_supported(cfg)}")


# --- arguments ------------------------------------------------------------------------------------

def check_arguments(cfg, groups) -> None:
    """Every key of a ``_target_`` node must be an argument of its target. Checked up front because a
    data source is only called at setup, which in the pipeline comes after stage 1 has trained."""
    bad = [kt for g in groups for kt in unknown_arguments(OmegaConf.select(cfg, g), g)]
    if bad:
        hint = f" ({_supported(cfg)})" if cfg.get("experiment_supports") else ""
        raise ValueError("config keys that their _target_ does not take: "
                         + "; ".join(f"{k} ({t} has no argument {k.rsplit('.', 1)[1]!r})" for k, t in bad)
                         + f". Remove them ({' '.join('~' + k for k, _ in bad)}) or correct their names{hint}")


def unknown_arguments(node, where: str) -> list[tuple[str, str]]:
    """(key, target) for the keys of ``node`` and the nodes below it that their ``_target_`` does not take."""
    found = []
    if "_target_" in node:
        params = inspect.signature(hydra.utils.get_object(node._target_)).parameters
        if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
            found += [(f"{where}.{k}", node._target_) for k in node if not str(k).startswith("_") and k not in params]
    for k, child in node.items_ex(resolve=False):
        if isinstance(child, DictConfig):
            found += unknown_arguments(child, f"{where}.{k}")
    return found


# --- data kind against model ----------------------------------------------------------------------

def check_pairing(datamodule, task, cfg, conf_dir: Path = CONF_DIR) -> None:
    """The datamodule's ``kind`` must be the task's ``datamodule_kind``; the message lists the shipped
    data and model options of each kind."""
    kind, wants = getattr(datamodule, "kind", None), getattr(task, "datamodule_kind", None)
    if kind == wants:
        return
    data, models = options_by_kind(conf_dir, "data", "kind"), options_by_kind(conf_dir, "model", "datamodule_kind")
    listed = "; ".join(f"{k} models ({', '.join(names)}) run on data={'|'.join(data.get(k, [])) or '(none shipped)'}"
                       for k, names in sorted(models.items()))
    raise ValueError(f"data={cfg.choices.data} provides {kind} data but model={cfg.choices.model} needs {wants} "
                     f"data" + (f". {listed}" if listed else ""))


def options_by_kind(conf_dir: Path, group: str, attribute: str) -> dict[str, list[str]]:
    """kind -> the options of ``conf/<group>/`` whose ``_target_`` class has ``attribute`` == kind
    (files below the group folder, such as ``data/base/``, are not options)."""
    found: dict[str, list[str]] = {}
    for path in sorted((Path(conf_dir) / group).glob("*.yaml")):
        target = _target(path, Path(conf_dir))
        try:
            kind = getattr(hydra.utils.get_object(target), attribute, None) if target else None
        except ImportError:         # an option whose code is not importable here is not listed
            kind = None
        if isinstance(kind, str) and kind:
            found.setdefault(kind, []).append(path.stem)
    return found


def _target(path: Path, conf_dir: Path) -> str | None:
    """The ``_target_`` a config file composes to: its own, else the last of its defaults' that has one."""
    node = OmegaConf.load(path)
    if "_target_" in node:
        return node._target_
    for entry in reversed(list(node.get("defaults") or [])):
        if not isinstance(entry, str) or entry == "_self_":      # {group: option} fills a sub-node
            continue
        name = entry.removeprefix("optional ").split("@")[0].strip()
        ref = (conf_dir / name.lstrip("/") if name.startswith("/") else path.parent / name).with_suffix(".yaml")
        target = _target(ref, conf_dir) if ref.is_file() else None
        if target:
            return target
    return None


# --- the forecaster's emotion network -------------------------------------------------------------

def check_emotion_channels(cfg, datamodule, task, needs_stage_1: bool) -> None:
    """The forecaster's emotion network must take the forecasting data's coordinates (C = 3 or 2).
    Checked before stage 1 trains (minutes), not when the first 2D window meets a 3D network."""
    if task.hparams.get("emotion_source", "none") == "none":
        return
    ecn_path = task.hparams.get("ecn_path")
    if needs_stage_1:
        ecn_c = hydra.utils.instantiate(cfg.ecn.data).channels
        what = f"the emotion network of stage 1 would train on data@ecn.data={cfg.ecn.choices.data} (C = {ecn_c})"
    elif ecn_path and Path(ecn_path).is_file():
        ecn_c = load_artifact(ecn_path)[1].get("C", 3)
        what = f"model.ecn_path={ecn_path} takes C = {ecn_c}"
    else:
        return
    datamodule.setup("fit")     # read now: a bad file or the wrong C fails before stage 1 trains, not after
    c = datamodule.channels
    if ecn_c != c:
        fix = "data@ecn.data=synthetic_2d (the synthetic walkers projected onto the image plane)" if c == 2 \
            else "data@ecn.data=synthetic (or another 3D emotion dataset)"
        if not needs_stage_1:
            fix = f"an ecn_path trained on C = {c} data, or no model.ecn_path and {fix}"
        raise ValueError(f"data={cfg.choices.data} has C = {c} coordinates per joint but {what}; use {fix}")
