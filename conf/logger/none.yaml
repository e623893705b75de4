# @package _global_
# No logger (and so no learning-rate monitor, which needs one): logger=none
logger: null
callbacks:
  lr_monitor: null
