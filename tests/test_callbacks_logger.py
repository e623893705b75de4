"""Callbacks and the logger are config groups (conf/callbacks/, conf/logger/): swapped from the
command line, filled with the run's own values, and outside the config hash."""
from pathlib import Path

import pytest
import torch
from lightning.pytorch.callbacks import EarlyStopping, LearningRateMonitor, ModelCheckpoint

from ewarenet.training.callbacks import StampRun, StartEpoch, instantiate_callbacks
from ewarenet.training.runs import CHECKPOINT_KEY, config_hash

SMOKE = ["experiment=smoke", "trainer.max_epochs=1", "test=false", "export=false"]
RUN = {"monitor": "val/emotion_acc", "mode": "max", "identity": {"run_id": "r1", "config_hash": "h", "seed": 0}}


def test_the_default_callbacks_take_the_runs_values(train_cfg):
    cbs = instantiate_callbacks(train_cfg(SMOKE).callbacks, **RUN)
    assert [type(c) for c in cbs] == [ModelCheckpoint, LearningRateMonitor, StartEpoch, StampRun]
    ckpt, stamp = cbs[0], cbs[3]
    assert ckpt.monitor == "val/emotion_acc" and ckpt.mode == "max" and ckpt.save_last and ckpt.dirpath.endswith(
        "run/checkpoints")
    assert stamp.identity == RUN["identity"] and type(stamp.identity) is dict      # plain: weights_only loads it


def test_callbacks_are_dropped_and_added_from_the_command_line(train_cfg):
    cfg = train_cfg([*SMOKE, "~callbacks.lr_monitor",
                     "+callbacks.early_stopping={_target_: lightning.pytorch.callbacks.EarlyStopping, "
                     "monitor: val/loss, patience: 3}"])
    cbs = instantiate_callbacks(cfg.callbacks, **RUN)
    assert [type(c) for c in cbs] == [ModelCheckpoint, StartEpoch, StampRun, EarlyStopping]


def test_a_callback_key_left_open_that_the_run_cannot_fill_is_named(train_cfg):
    cfg = train_cfg([*SMOKE, "+callbacks.early_stopping={_target_: lightning.pytorch.callbacks.EarlyStopping, "
                             "monitor: val/loss, patience: ???}"])
    with pytest.raises(ValueError, match=r"callbacks\.early_stopping\.patience is \?\?\? .*identity, mode, monitor"):
        instantiate_callbacks(cfg.callbacks, **RUN)


def test_callbacks_and_logger_are_outside_the_config_hash(train_cfg):
    base = config_hash(train_cfg(SMOKE))
    assert config_hash(train_cfg([*SMOKE, "logger=csv"])) == base
    assert config_hash(train_cfg([*SMOKE, "logger=none"])) == base
    assert config_hash(train_cfg([*SMOKE, "callbacks.model_checkpoint.save_top_k=3"])) == base
    assert config_hash(train_cfg([*SMOKE, "checkpoint.monitor=val/loss"])) != base    # which checkpoint is tested


@pytest.mark.slow
@pytest.mark.parametrize("logger, writes", [("csv", "csv/metrics.csv"), ("none", None)])
def test_other_loggers_train(logger, writes, train_cfg):
    from train import train

    cfg = train_cfg([*SMOKE, f"logger={logger}"])
    metrics = train(cfg)
    run = Path(cfg.paths.output_dir)
    assert not (run / "tensorboard").exists() and (run / "metrics.json").is_file()
    assert writes is None or (run / writes).is_file()
    assert writes is not None or not any(p.name.endswith(".csv") for p in run.rglob("*"))
    last = torch.load(run / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=True)
    assert last[CHECKPOINT_KEY]["run_id"] == metrics["run_id"] and metrics["started_at_epoch"] == 0
