_target_: lightning.pytorch.Trainer
accelerator: cpu
devices: 1
max_epochs: 20
log_every_n_steps: 10
check_val_every_n_epoch: 1
# deterministic algorithms (torch.use_deterministic_algorithms): with the seed, the same machine and
# the same thread count (torch.get_num_threads(), recorded in metrics.json) repeat a run bit for bit
deterministic: true
enable_progress_bar: true
enable_model_summary: true
