# The callbacks of a training run, by name: drop one with ~callbacks.<name>, add one with
# +callbacks.<name>='{_target_: ...}'. A key left ??? is the run's own value, filled in by train.py.
model_checkpoint:       # checkpoints/: the best on validation (tested, exported) + last.ckpt (resume)
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: best-{epoch:03d}
  monitor: ???          # checkpoint.monitor, else the task's own (emotion: val/emotion_acc, forecast: val/mpjpe)
  mode: ???             # checkpoint.mode, else the task's (max, min)
  save_top_k: 1
  save_last: true
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: epoch
start_epoch:            # the epoch training (re)started at: metrics.json's started_at_epoch
  _target_: ewarenet.training.callbacks.StartEpoch
stamp_run:              # every checkpoint carries the run's identity, which evaluate.py checks
  _target_: ewarenet.training.callbacks.StampRun
  identity: ???         # run_id, config_hash, seed
