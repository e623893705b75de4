# @package _global_
# The quick budget's settings (4 worlds, DummyVecEnv, 16 x 16 gait images, Adam) run ten times as
# long: 1M steps, for the issue's long runs on this 2-core CPU (README: measured wall times).
# Interrupted? `resume=<run dir>` continues from the newest checkpoint.
defaults:
  - quick
  - _self_

total_timesteps: 1000000
checkpoint_every: 100000
eval_episodes: 10
