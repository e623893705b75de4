# <run>/tensorboard/: scalars, learning rate, confusion matrices and forecast pictures
_target_: lightning.pytorch.loggers.TensorBoardLogger
save_dir: ${paths.output_dir}
name: tensorboard
version: ""
default_hp_metric: false
