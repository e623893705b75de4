"""Train and evaluate a model: ``python train.py [overrides]`` (Hydra; see README).

With no arguments this is the intent pipeline: the Emotion Context Network is trained first (the
``ecn`` block of the config, into ``<run>/ecn/``), then the emotion-gated forecaster on the
synthetic walkers with emotion from that network; ``export/`` gets ``ecn.pt``, ``forecaster.pt``
and ``intent.pt`` (and their ``.onnx`` twins with the onnx extra installed). ``model=ecn_cpu data=<emotion data>`` trains the emotion network alone.
Models with nothing to train (zero / constant velocity) are evaluated on validation and test.

``train(cfg)`` runs in-process too (tests call it with a composed config). A run directory holds one
run: ``run.json`` (its ``run_id``, also written into config.yaml, split.json, metrics.json and every
checkpoint; a fresh run refuses a directory that holds another), ``config.yaml`` (resolved),
``checkpoints/`` (best on validation + last), ``tensorboard/``,
``split.json`` (which gait went where), ``metrics.json`` (test metrics of the best checkpoint) and
``export/`` (the artifacts and ``manifest.json``, their index).

The steps live beside it: the config checks in ``ewarenet/training/checks.py``, the run's identity, resume
rules and files in ``ewarenet/training/runs.py``, the pipeline's emotion stage and the export in
``ewarenet/training/pipeline.py`` (each task exports itself), the callbacks and the logger in ``conf/``.
"""
from __future__ import annotations

import os
import time
from pathlib import Path

os.environ.setdefault("EWARENET_ROOT", str(Path(__file__).resolve().parent))

import hydra  # noqa: E402
import lightning as L  # noqa: E402
from omegaconf import DictConfig  # noqa: E402

from ewarenet.training.callbacks import fit_record, instantiate_callbacks  # noqa: E402
from ewarenet.training.checks import prepare  # noqa: E402
from ewarenet.training.pipeline import export_best, train_emotion_stage  # noqa: E402
from ewarenet.training.runs import (  # noqa: E402
    environment, finish_run, register_resolvers, resume_checkpoint, run_record, start_run, write_split)

register_resolvers()        # ${run_tag:} in conf/train.yaml's run and sweep directories


def train(cfg: DictConfig, parent: str | None = None) -> dict:
    """One run into ``cfg.paths.output_dir``; ``parent``: the pipeline's run_id when this is its stage 1."""
    t0 = time.time()
    L.seed_everything(int(cfg.seed), workers=True)
    run_dir = Path(cfg.paths.output_dir)
    # checked before the directory is claimed, so a corrected command can reuse it
    datamodule, task, needs_stage_1 = prepare(cfg, stage=parent is not None)
    run_id = start_run(run_dir, cfg, parent)
    stage_1 = None
    if needs_stage_1:       # the intent pipeline: its emotion network first, then a forecaster reading it
        stage_1, task = train_emotion_stage(cfg, run_dir, run_id, train)
    metrics = run_record(cfg, run_id)
    trainable = getattr(task, "trainable", True)
    logger = hydra.utils.instantiate(cfg.logger) if cfg.get("logger") else False
    if trainable:
        callbacks = instantiate_callbacks(
            cfg.get("callbacks"), monitor=cfg.checkpoint.monitor or task.monitor,
            mode=cfg.checkpoint.mode or task.monitor_mode,
            identity={"run_id": run_id, "config_hash": metrics["config_hash"], "seed": metrics["seed"]})
        trainer = hydra.utils.instantiate(cfg.trainer, logger=logger, callbacks=callbacks, default_root_dir=str(run_dir))
        resume_from = resume_checkpoint(cfg.resume, run_dir, after_stage_1=stage_1 is not None)
        trainer.fit(task, datamodule=datamodule, ckpt_path=resume_from)
        metrics.update(fit_record(trainer, run_dir, resume_from), environment=environment())
        if stage_1 is not None:
            metrics["emotion_stage"] = {k: stage_1.get(k) for k in ("test", "best_checkpoint", "config_hash")}
    else:                   # nothing to train (a baseline): no fit, no checkpoint; validation and test
        trainer = hydra.utils.instantiate(cfg.trainer, logger=logger, default_root_dir=str(run_dir),
                                          enable_checkpointing=False)
        (val,) = trainer.validate(task, datamodule=datamodule)
        metrics.update(trained=False, val={k: float(v) for k, v in val.items()}, environment=environment())
    if cfg.test:            # the checkpoint was chosen on validation only; this is its one look at the test split
        (results,) = trainer.test(task, datamodule=datamodule, ckpt_path="best" if trainable else None)
        metrics.update(test_split=datamodule.test_split, test={k: float(v) for k, v in results.items()})
    if not trainer.is_global_zero:
        return metrics
    metrics["data"] = write_split(run_dir, datamodule, run_id)
    if cfg.export and trainable:
        metrics["export"] = export_best(task, trainer.checkpoint_callback.best_model_path, run_dir, datamodule,
                                        metrics, onnx=bool(cfg.get("export_onnx", True)))
    return finish_run(run_dir, metrics, t0)


@hydra.main(version_base="1.3", config_path="conf", config_name="train")
def main(cfg: DictConfig) -> None:
    train(cfg)


if __name__ == "__main__":
    main()
