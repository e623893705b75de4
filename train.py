"""Train and evaluate a model: ``python train.py [overrides]`` (Hydra; see README).

With no arguments this is the intent pipeline: the Emotion Context Network is trained first (the
``ecn`` block of the config, into ``<run>/ecn/``), then the emotion-gated forecaster on the
synthetic walkers with emotion from that network; ``export/`` gets ``ecn.pt``, ``forecaster.pt``
and ``intent.pt``. ``model=ecn_cpu data=<emotion data>`` trains the emotion network alone.
Models with nothing to train (zero / constant velocity) are evaluated on validation and test.

``train(cfg)`` runs in-process too (tests call it with a composed config). A run directory holds
``config.yaml`` (resolved), ``checkpoints/`` (best on validation + last), ``tensorboard/``,
``split.json`` (which gait went where), ``metrics.json`` (test metrics of the best checkpoint) and
``export/ecn.pt`` + ``export/manifest.json``.
"""
from __future__ import annotations

import hashlib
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
from ewarenet.tasks.emotion import EmotionTask  # noqa: E402
from ewarenet.tasks.forecast import ForecastTask  # noqa: E402

log = logging.getLogger("train")

# keys that do not change what a run computes: excluded from the config hash
_NOT_HASHED = ("seed", "paths", "resume", "test", "export", "choices", "hydra")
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
    if resume in (None, False, "false", "False", ""):
        return None
    path = run_dir / "checkpoints" / "last.ckpt" if resume in (True, "true", "True") else Path(str(resume))
    if not path.is_file():
        raise FileNotFoundError(f"resume={resume!r}: no checkpoint at {path}. To continue an interrupted run, "
                                "start it again with the same hydra.run.dir and resume=true")
    return str(path)


def train(cfg: DictConfig) -> dict:
    t0 = time.time()
    L.seed_everything(int(cfg.seed), workers=True)
    run_dir = Path(cfg.paths.output_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    rank0 = int(os.environ.get("LOCAL_RANK", 0)) == 0 and int(os.environ.get("NODE_RANK", 0)) == 0
    if rank0:
        (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))

    if cfg.model.get("ecn_path"):    # absolute, so evaluate.py finds it from any working directory
        cfg.model.ecn_path = str(Path(cfg.model.ecn_path).resolve())
    datamodule = hydra.utils.instantiate(cfg.data)
    task = hydra.utils.instantiate(cfg.model)
    _check_pairing(datamodule, task, cfg)
    emotion_stage = None
    if isinstance(task, ForecastTask) and task.hparams.emotion_source == "ecn" and not task.hparams.ecn_path:
        emotion_stage = _train_emotion_stage(cfg, run_dir)
        cfg.model.ecn_path = str(run_dir / "ecn" / "export" / "ecn.pt")
        if rank0:   # the config on disk is the one this stage trains with
            (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
        L.seed_everything(int(cfg.seed), workers=True)
        task = hydra.utils.instantiate(cfg.model)
    monitor = cfg.checkpoint.monitor or task.monitor
    mode = cfg.checkpoint.mode or task.monitor_mode
    if not getattr(task, "trainable", True):
        return _evaluate_only(cfg, run_dir, datamodule, task, t0)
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
    trainer.callbacks.append(start)
    trainer.fit(task, datamodule=datamodule, ckpt_path=resume_from)

    metrics: dict = {"seed": int(cfg.seed), "config_hash": config_hash(cfg),
                     "choices": OmegaConf.to_container(cfg.choices, resolve=True),
                     "best_checkpoint": os.path.relpath(ckpt.best_model_path, run_dir) if ckpt.best_model_path else None,
                     "best_val": {monitor: float(ckpt.best_model_score)}
                     if ckpt.best_model_score is not None else {},
                     "epochs_trained": int(trainer.current_epoch),
                     "resumed_from": os.path.relpath(resume_from, run_dir) if resume_from else None,
                     "started_at_epoch": start.epoch}
    if emotion_stage is not None:
        metrics["emotion_stage"] = {k: emotion_stage.get(k) for k in ("test", "best_checkpoint", "config_hash")}
    if cfg.test:
        # the checkpoint was chosen on validation only; this is its one look at the test split
        (results,) = trainer.test(task, datamodule=datamodule, ckpt_path="best")
        metrics["test_split"] = datamodule.test_split
        metrics["test"] = {k: float(v) for k, v in results.items()}
    if not trainer.is_global_zero:
        return metrics
    datamodule.write_split(run_dir / "split.json")
    metrics["data"] = datamodule.report
    if cfg.export and isinstance(task, EmotionTask):
        best = EmotionTask.load_from_checkpoint(ckpt.best_model_path, map_location="cpu")
        path = export_emotion_net(best.net, run_dir / "export", fps=datamodule.fps,
                                  extra={"source_checkpoint": metrics["best_checkpoint"],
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


def _train_emotion_stage(cfg: DictConfig, run_dir: Path) -> dict:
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
        if done.get("config_hash") != config_hash(stage):
            raise ValueError(f"{stage_dir} holds an emotion network trained with another config; "
                             "start the run in a new directory")
        log.info("emotion stage already trained: %s", stage_dir)
        return done
    stage.resume = bool(cfg.resume) and (stage_dir / "checkpoints" / "last.ckpt").is_file()
    stage.export = True
    log.info("training the emotion network first (%s)", stage_dir)
    return train(stage)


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


def _evaluate_only(cfg, run_dir: Path, datamodule, task, t0: float) -> dict:
    """A model with no parameters (a baseline): no fit, no checkpoint; validation and test metrics."""
    trainer = hydra.utils.instantiate(cfg.trainer, logger=TensorBoardLogger(save_dir=str(run_dir), name="tensorboard",
                                                                            version="", default_hp_metric=False),
                                      default_root_dir=str(run_dir), enable_checkpointing=False)
    (val,) = trainer.validate(task, datamodule=datamodule)
    metrics: dict = {"seed": int(cfg.seed), "config_hash": config_hash(cfg),
                     "choices": OmegaConf.to_container(cfg.choices, resolve=True), "trained": False,
                     "val": {k: float(v) for k, v in val.items()}}
    if cfg.test:
        (res,) = trainer.test(task, datamodule=datamodule)
        metrics["test_split"] = datamodule.test_split
        metrics["test"] = {k: float(v) for k, v in res.items()}
    if trainer.is_global_zero:
        datamodule.write_split(run_dir / "split.json")
        metrics["data"] = datamodule.report
        metrics["wall_time_s"] = round(time.time() - t0, 1)
        (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=1))
        log.info("run directory: %s", run_dir)
    return metrics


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
