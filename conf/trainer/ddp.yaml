# Lightning DDP: one process per device. One node:  python train.py trainer=ddp trainer.devices=4
# Several nodes: see README "Several GPUs or nodes". On CPUs Lightning uses the gloo backend.
defaults:
  - cpu
  - _self_
accelerator: auto
devices: 2
num_nodes: 1
strategy: ddp
sync_batchnorm: false     # true on GPUs (SyncBatchNorm does not run on CPU processes)
use_distributed_sampler: true
deterministic: warn        # on GPUs some ops have no deterministic kernel: warn, do not fail
