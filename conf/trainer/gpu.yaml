defaults:
  - cpu
  - _self_
accelerator: gpu
devices: 1
precision: 32-true
deterministic: warn        # on GPUs some ops have no deterministic kernel: warn, do not fail
