"""Train and evaluate a model: ``python train.py [overrides]`` (Hydra; see README).

With no arguments this is the intent pipeline: the Emotion Context Network is trained first (the
``ecn`` block of the config, into ``<run>/ecn/``), then the emotion-gated forecaster on the
synthetic walkers with emotion from that network; ``export/`` gets ``ecn.pt``, ``forecaster.pt``
and ``intent.pt``. ``model=ecn_cpu data=<emotion data>`` trains the emotion network alone.
Models with nothing to train (zero / constant velocity) are evaluated on validation and test.

``train(cfg)`` runs in-process too (tests call it with a composed config). A run directory holds one
run: ``run.json`` (its ``run_id``, also written into config.yaml, split.json, metrics.json and every
checkpoint; a fresh run refuses a directory that holds another), ``config.yaml`` (resolved),
``checkpoints/`` (best on validation + last), ``tensorboard/``,
``split.json`` (which gait went where), ``metrics.json`` (test metrics of the best checkpoint) and
``export/ecn.pt`` + ``export/manifest.json``.
"""
from __future__ import annotations

import hashlib
import inspect
import json
import logging
import os
import time
from pathlib import Path

os.environ.setdefault("EWARENET_ROOT", str(Path(__file__).resolve().parent))

import hydra  # noqa: E402
import lightning as L  # noqa: E402
import torch  # noqa: E402
from lightning.pytorch.callbacks import LearningRateMonitor, ModelCheckpoint  # noqa: E402
from lightning.pytorch.loggers import TensorBoardLogger  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

from ewarenet.export import export_emotion_net, load_artifact  # noqa: E402
from ewarenet.runs import (  # noqa: E402
    CHECKPOINT_KEY, check_checkpoint, claim_run_dir, is_resume, read_identity, register_resolvers)
from ewarenet.tasks.emotion import EmotionTask  # noqa: E402
from ewarenet.tasks.forecast import ForecastTask  # noqa: E402

log = logging.getLogger("train")
register_resolvers()        # ${run_tag:} in conf/train.yaml's run and sweep directories

# keys that do not change what a run computes: excluded from the config hash
_NOT_HASHED = ("seed", "paths", "resume", "test", "export", "choices", "hydra", "experiment_supports")
# the k-fold test fold: like the seed, runs differing only in it are one row (mean +- std over folds)
_NOT_HASHED_DATA = ("fold",)


def config_hash(cfg: DictConfig) -> str:
    """Identifies what a run computes, apart from its seed and k-fold fold: runs differing only in
    those share it."""
    c = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
    c.seed = 0                      # everything interpolated from ${seed} drops out with it
    c = OmegaConf.to_container(c, resolve=True)
    for k in _NOT_HASHED:
        c.pop(k, None)
    for k in _NOT_HASHED_DATA:
        c.get("data", {}).pop(k, None)
    c.get("model", {}).pop("ecn_path", None)     # where stage 1 wrote its artifact, not what it is
    return hashlib.sha1(json.dumps(c, sort_keys=True, default=str).encode()).hexdigest()[:10]


def resume_checkpoint(resume, run_dir: Path) -> str | None:
    """``resume``: false | true (this run directory's last.ckpt) | a .ckpt path."""
    if not is_resume(resume):
        return None
    path = run_dir / "checkpoints" / "last.ckpt" if resume in (True, "true", "True") else Path(str(resume))
    if not path.is_file():
        raise FileNotFoundError(f"resume={resume!r}: no checkpoint at {path}. To continue an interrupted run, "
                                "start it again with the same hydra.run.dir and resume=true")
    check_checkpoint(path)      # a cut-off file fails here, by name, not inside fit
    return str(path)


def train(cfg: DictConfig, parent: str | None = None) -> dict:
    """``parent``: the pipeline's run_id when this is its stage 1 (the emotion network)."""
    t0 = time.time()
    L.seed_everything(int(cfg.seed), workers=True)
    run_dir = Path(cfg.paths.output_dir)
    rank0 = int(os.environ.get("LOCAL_RANK", 0)) == 0 and int(os.environ.get("NODE_RANK", 0)) == 0
    if cfg.model.get("ecn_path"):    # absolute, so evaluate.py finds it from any working directory
        cfg.model.ecn_path = str(Path(cfg.model.ecn_path).resolve())
    datamodule, task, needs_stage_1 = prepare(cfg, stage=parent is not None)
    # claimed only once the config passed its checks, so a corrected command can reuse the directory;
    # rank 0 claims it before DDP starts the other ranks, which re-enter train() and find it claimed
    run_id = (claim_run_dir(run_dir, cfg.resume, parent) if rank0 else (read_identity(run_dir) or {})).get("run_id")
    if rank0:
        _write_config(run_dir, cfg, run_id)
    emotion_stage = None
    if needs_stage_1:
        emotion_stage = _train_emotion_stage(cfg, run_dir, run_id)
        cfg.model.ecn_path = str(run_dir / "ecn" / "export" / "ecn.pt")
        if rank0:   # the config on disk is the one this stage trains with
            _write_config(run_dir, cfg, run_id)
        L.seed_everything(int(cfg.seed), workers=True)
        task = hydra.utils.instantiate(cfg.model)
    monitor = cfg.checkpoint.monitor or task.monitor
    mode = cfg.checkpoint.mode or task.monitor_mode
    if not getattr(task, "trainable", True):
        return _evaluate_only(cfg, run_dir, datamodule, task, t0, run_id)
    ckpt = ModelCheckpoint(dirpath=run_dir / "checkpoints", filename="best-{epoch:03d}",
                           monitor=monitor, mode=mode, save_top_k=1, save_last=True)
    logger = TensorBoardLogger(save_dir=str(run_dir), name="tensorboard", version="", default_hp_metric=False)
    trainer = hydra.utils.instantiate(cfg.trainer, logger=logger, callbacks=[ckpt, LearningRateMonitor("epoch")],
                                      default_root_dir=str(run_dir))
    # a pipeline interrupted during stage 1 has no main checkpoint yet: its main stage starts fresh
    interrupted_in_stage_1 = emotion_stage is not None and not (run_dir / "checkpoints" / "last.ckpt").is_file()
    resume_from = None if interrupted_in_stage_1 and cfg.resume in (True, "true", "True") \
        else resume_checkpoint(cfg.resume, run_dir)
    start = _StartEpoch()
    trainer.callbacks += [start, _StampRun({"run_id": run_id, "config_hash": config_hash(cfg), "seed": int(cfg.seed)})]
    trainer.fit(task, datamodule=datamodule, ckpt_path=resume_from)

    metrics: dict = {"run_id": run_id, "seed": int(cfg.seed), "config_hash": config_hash(cfg),
                     "choices": OmegaConf.to_container(cfg.choices, resolve=True),
                     "best_checkpoint": os.path.relpath(ckpt.best_model_path, run_dir) if ckpt.best_model_path else None,
                     "best_val": {monitor: float(ckpt.best_model_score)}
                     if ckpt.best_model_score is not None else {},
                     "epochs_trained": int(trainer.current_epoch),
                     "resumed_from": os.path.relpath(resume_from, run_dir) if resume_from else None,
                     "started_at_epoch": start.epoch, "environment": _environment()}
    if emotion_stage is not None:
        metrics["emotion_stage"] = {k: emotion_stage.get(k) for k in ("test", "best_checkpoint", "config_hash")}
    if cfg.test:
        # the checkpoint was chosen on validation only; this is its one look at the test split
        (results,) = trainer.test(task, datamodule=datamodule, ckpt_path="best")
        metrics["test_split"] = datamodule.test_split
        metrics["test"] = {k: float(v) for k, v in results.items()}
    if not trainer.is_global_zero:
        return metrics
    _write_split(datamodule, run_dir, run_id)
    metrics["data"] = datamodule.report
    if cfg.export and isinstance(task, EmotionTask):
        best = EmotionTask.load_from_checkpoint(ckpt.best_model_path, map_location="cpu")
        path = export_emotion_net(best.net, run_dir / "export", fps=datamodule.fps,
                                  extra={"source_checkpoint": metrics["best_checkpoint"], "run_id": run_id,
                                         "config_hash": metrics["config_hash"], "seed": metrics["seed"],
                                         "trained_on": datamodule.name})
        metrics["export"] = {"path": os.path.relpath(path, run_dir), "max_abs_diff_vs_eager": _parity(best.net, path)}
    if cfg.export and isinstance(task, ForecastTask):
        metrics["export"] = _export_forecaster(ckpt.best_model_path, run_dir, datamodule, metrics)
    metrics["wall_time_s"] = round(time.time() - t0, 1)
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=1))
    log.info("run directory: %s", run_dir)
    log.info("test metrics: %s", json.dumps(metrics.get("test", {}), indent=1))
    return metrics


def _write_config(run_dir: Path, cfg: DictConfig, run_id: str | None) -> None:
    """The resolved config, with the run_id that evaluate.py matches against the checkpoint and split."""
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml({**OmegaConf.to_container(cfg, resolve=True),
                                                            "run_id": run_id}))


def _write_split(datamodule, run_dir: Path, run_id: str | None) -> None:
    (run_dir / "split.json").write_text(json.dumps({"run_id": run_id, **datamodule.split_record()}, indent=1))


def _train_emotion_stage(cfg: DictConfig, run_dir: Path, run_id: str | None) -> dict:
    """Stage 1: train the emotion network the forecaster's gate will read, into ``<run>/ecn/``.
    Done once: a resumed pipeline whose stage 1 finished reuses it."""
    stage_dir = run_dir / "ecn"
    stage = OmegaConf.create(OmegaConf.to_container(cfg, resolve=False))
    stage.data, stage.model = cfg.ecn.data, cfg.ecn.model
    stage.trainer.max_epochs = cfg.ecn.max_epochs
    stage.paths.output_dir = str(stage_dir)
    stage.choices = cfg.ecn.choices
    stage.checkpoint = {"monitor": None, "mode": None}     # the emotion task's own
    if (stage_dir / "metrics.json").is_file() and (stage_dir / "export" / "ecn.pt").is_file():
        done = json.loads((stage_dir / "metrics.json").read_text())
        # seed and fold are outside the hash (runs differing only in them share a table row), so check them too
        wanted = {"config": config_hash(stage), "seed": int(cfg.seed), "fold": stage.data.get("fold")}
        found = {"config": done.get("config_hash"), "seed": done.get("seed"),
                 "fold": (done.get("data") or {}).get("fold", stage.data.get("fold"))}
        if wanted != found:
            differ = ", ".join(f"{k} {found[k]} (this run: {wanted[k]})" for k in wanted if wanted[k] != found[k])
            raise ValueError(f"{stage_dir} holds an emotion network trained with another config ({differ}); "
                             "start the run in a new directory")
        log.info("emotion stage already trained: %s", stage_dir)
        return done
    stage.resume = bool(cfg.resume) and (stage_dir / "checkpoints" / "last.ckpt").is_file()
    stage.export = True
    log.info("training the emotion network first (%s)", stage_dir)
    return train(stage, parent=run_id)


def _export_forecaster(best_path: str, run_dir: Path, datamodule, metrics: dict) -> dict:
    """forecaster.pt and intent.pt (with the stage-1 ecn.pt inside and copied beside them)."""
    import shutil

    from ewarenet.export import export_intent, load_artifact

    best = ForecastTask.load_from_checkpoint(best_path, map_location="cpu").eval()
    ecn_path = best.hparams.ecn_path
    emotion_net = None
    out = run_dir / "export"
    # the gate was trained on the ECN's output (ecn), or on labels that the ECN stands in for once
    # deployed (labels + an ecn_path); with neither, intent.pt reports uniform emotion (its manifest says so)
    use_ecn = best.hparams.emotion_source == "ecn" or (
        best.hparams.emotion_source == "labels" and ecn_path and Path(ecn_path).is_file())
    if use_ecn:
        emotion_net, ecn_manifest = load_artifact(ecn_path)
        if ecn_manifest.get("C", 3) != datamodule.channels:
            raise ValueError(f"{ecn_path} takes C = {ecn_manifest.get('C', 3)} coordinates, the forecasting data "
                             f"have C = {datamodule.channels}; for 2D data train it with data@ecn.data=synthetic_2d")
        out.mkdir(parents=True, exist_ok=True)
        if Path(ecn_path).resolve() != (out / "ecn.pt").resolve():
            shutil.copy(ecn_path, out / "ecn.pt")
            index = json.loads((out / "manifest.json").read_text()) if (out / "manifest.json").is_file() else {}
            index["ecn.pt"] = ecn_manifest
            (out / "manifest.json").write_text(json.dumps(index, indent=1))
    paths = export_intent(best, out, coords=datamodule.coords, fps=datamodule.fps, stats=datamodule.stats,
                          emotion_net=emotion_net,
                          extra={"config_hash": metrics["config_hash"], "seed": metrics["seed"],
                                 "source_checkpoint": metrics["best_checkpoint"], "trained_on": datamodule.name})
    return {name: os.path.relpath(p, run_dir) for name, p in paths.items()}


def _check_pairing(datamodule, task, cfg) -> None:
    kind, wants = getattr(datamodule, "kind", None), getattr(task, "datamodule_kind", None)
    if kind != wants:
        raise ValueError(
            f"data={cfg.choices.data} provides {kind} data but model={cfg.choices.model} needs {wants} data. "
            "Emotion models (ecn_cpu, ecn_paper) train on labelled gaits (data=synthetic|ewalk|elmd|step_cvae); "
            "forecasting models (zero_velocity, constant_velocity, root_velocity, gru, dct_mlp, transformer) run on windows "
            "(data=synthetic_walks|ntu|posetrack|npz)")


def prepare(cfg: DictConfig, stage: bool = False) -> tuple:
    """Check a composed config and instantiate its data and model, before anything is written or trained:
    (datamodule, task, whether the intent pipeline trains its emotion network first). ``stage``: this is
    that emotion network (checked with its pipeline already)."""
    if not stage:
        _check_experiment(cfg)
    _check_arguments(cfg, ("data", "model", "trainer"))
    datamodule = hydra.utils.instantiate(cfg.data)
    task = hydra.utils.instantiate(cfg.model)
    _check_pairing(datamodule, task, cfg)
    needs_stage_1 = (isinstance(task, ForecastTask) and task.hparams.emotion_source == "ecn"
                     and not task.hparams.ecn_path)
    if needs_stage_1:
        _check_arguments(cfg, ("ecn.data", "ecn.model"))
    _check_emotion_channels(cfg, datamodule, task, needs_stage_1)
    return datamodule, task, needs_stage_1


# experiment_supports keys -> the config groups they name
_GROUPS = {"data": "data", "model": "model", "ecn_data": "data@ecn.data", "ecn_model": "model@ecn.model"}


def _supported(cfg) -> str:
    return f"experiment={cfg.choices.experiment} supports " + "; ".join(
        f"{_GROUPS[g]}={'|'.join(v)}" for g, v in cfg.experiment_supports.items())


def _check_experiment(cfg) -> None:
    """An experiment's overrides are written for certain data and models (its ``experiment_supports``):
    with others they would reach a constructor that does not take them."""
    if not cfg.get("experiment_supports"):
        return
    chosen = {"data": cfg.choices.data, "model": cfg.choices.model,
              "ecn_data": cfg.ecn.choices.data, "ecn_model": cfg.ecn.choices.model}
    wrong = [f"{_GROUPS[g]}={chosen[g]}" for g, ok in cfg.experiment_supports.items() if chosen[g] not in ok]
    if wrong:
        raise ValueError(f"experiment={cfg.choices.experiment} does not fit {', '.join(wrong)}: {_supported(cfg)}")


def _check_arguments(cfg, groups) -> None:
    """Every key of a ``_target_`` node must be an argument of its target. Checked up front because a
    data source is only called at setup, which in the pipeline comes after stage 1 has trained."""
    bad = [kt for g in groups for kt in _unknown_arguments(OmegaConf.select(cfg, g), g)]
    if bad:
        hint = f" ({_supported(cfg)})" if cfg.get("experiment_supports") else ""
        raise ValueError("config keys that their _target_ does not take: "
                         + "; ".join(f"{k} ({t} has no argument {k.rsplit('.', 1)[1]!r})" for k, t in bad)
                         + f". Remove them ({' '.join('~' + k for k, _ in bad)}) or correct their names{hint}")


def _unknown_arguments(node, where: str) -> list[tuple[str, str]]:
    """(key, target) for the keys of ``node`` and the nodes below it that their ``_target_`` does not take."""
    found = []
    if "_target_" in node:
        params = inspect.signature(hydra.utils.get_object(node._target_)).parameters
        if not any(p.kind is p.VAR_KEYWORD for p in params.values()):
            found += [(f"{where}.{k}", node._target_) for k in node if not str(k).startswith("_") and k not in params]
    for k, child in node.items_ex(resolve=False):
        if isinstance(child, DictConfig):
            found += _unknown_arguments(child, f"{where}.{k}")
    return found


def _check_emotion_channels(cfg, datamodule, task, needs_stage_1: bool) -> None:
    """The forecaster's emotion network must take the forecasting data's coordinates (C = 3 or 2).
    Checked before stage 1 trains (minutes), not when the first 2D window meets a 3D network."""
    if not isinstance(task, ForecastTask) or task.hparams.emotion_source == "none":
        return
    ecn_path = task.hparams.ecn_path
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


def _evaluate_only(cfg, run_dir: Path, datamodule, task, t0: float, run_id: str | None) -> dict:
    """A model with no parameters (a baseline): no fit, no checkpoint; validation and test metrics."""
    trainer = hydra.utils.instantiate(cfg.trainer, logger=TensorBoardLogger(save_dir=str(run_dir), name="tensorboard",
                                                                            version="", default_hp_metric=False),
                                      default_root_dir=str(run_dir), enable_checkpointing=False)
    (val,) = trainer.validate(task, datamodule=datamodule)
    metrics: dict = {"run_id": run_id, "seed": int(cfg.seed), "config_hash": config_hash(cfg),
                     "choices": OmegaConf.to_container(cfg.choices, resolve=True), "trained": False,
                     "val": {k: float(v) for k, v in val.items()}, "environment": _environment()}
    if cfg.test:
        (res,) = trainer.test(task, datamodule=datamodule)
        metrics["test_split"] = datamodule.test_split
        metrics["test"] = {k: float(v) for k, v in res.items()}
    if trainer.is_global_zero:
        _write_split(datamodule, run_dir, run_id)
        metrics["data"] = datamodule.report
        metrics["wall_time_s"] = round(time.time() - t0, 1)
        (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=1))
        log.info("run directory: %s", run_dir)
    return metrics


def _environment() -> dict:
    """What a bit-for-bit repeat of the run needs besides its config: CPU kernels reduce in an order
    that depends on the thread count, so a run with other threads gives (slightly) other numbers."""
    import platform

    return {"torch": torch.__version__, "threads": torch.get_num_threads(), "machine": platform.machine(),
            "deterministic": torch.are_deterministic_algorithms_enabled()}


class _StampRun(L.Callback):
    """Every checkpoint carries its run's identity, which evaluate.py checks against the run directory."""

    def __init__(self, identity: dict):
        self.identity = identity

    def on_save_checkpoint(self, trainer, pl_module, checkpoint):
        checkpoint[CHECKPOINT_KEY] = dict(self.identity)


class _StartEpoch(L.Callback):
    """Remembers the epoch training (re)started at: 0 for a fresh run, > 0 after resume."""

    epoch: int | None = None

    def on_train_start(self, trainer, pl_module):
        self.epoch = int(trainer.current_epoch)


def _parity(net: torch.nn.Module, path: Path) -> float:
    """Check the exported artifact against the eager model on random gaits; fail loudly on mismatch."""
    module, _ = load_artifact(path)
    gaits = torch.randn(4, 60, 16, net.in_channels, generator=torch.Generator().manual_seed(0))
    with torch.no_grad():
        from ewarenet.models.ecn import split_probabilities

        eager = split_probabilities(net.eval()(gaits))
        scripted = module(gaits)
    diff = max(float((a - b).abs().max()) for a, b in zip(eager, scripted))
    if diff > 1e-5:
        raise RuntimeError(f"exported {path} disagrees with the eager model (max abs diff {diff:g})")
    return diff


@hydra.main(version_base="1.3", config_path="conf", config_name="train")
def main(cfg: DictConfig) -> None:
    train(cfg)


if __name__ == "__main__":
    main()
