# @package _global_
# The paper-sized run for a GPU or many cores: vec=subproc (forkserver), the paper's RMSProp
# (lr 4e-5, eps 5e-5) and 244 x 244 gait images. Budget: 5M steps. Wall time, an ESTIMATE (not run):
# 2-4 h on 16 cores + one GPU at 400-700 steps/s (the worlds step in 16 workers; the intent call, the
# comfort-shaped scans and f_traj's images are built in the main process, which bounds the rate).
total_timesteps: 5000000
n_envs: 16
vec: subproc
image_size: [244, 244]
pedestrians: 8
stages: [policy_empty, policy_obstacles, policy_crowd, [policy_crowd, crossing, obstacles, dense, paper5, paper6]]
success_threshold: 0.8
success_window: 200
checkpoint_every: 100000
normalize_reward: true
optimizer: rmsprop
optimizer_eps: 5.0e-5
log_std_init: -0.5
goal_tolerance: 0.1     # the paper's xi
eval_episodes: 20
ppo: {learning_rate: 4.0e-5, n_steps: 512, batch_size: 1024, n_epochs: 4, gamma: 0.99, gae_lambda: 0.95,
      clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
