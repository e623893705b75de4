# @package _global_
# The 2-core CPU run (< 30 min per policy; README: measured steps/s and wall time).
# budget: ~84 steps/s (ewarenet) and ~150 (crowdmove) estimated for these PPO settings on this 2-core
# CPU while shared (3-4 busy processes), from measured 4- and 10-epoch runs: ~20 and ~11 min
total_timesteps: 100000
n_envs: 4
vec: dummy
image_size: [16, 16]    # gait images (the paper: 244 x 244)
# arrival in training (m): the table's 0.3, not the paper's xi = 0.1 (budget=full). 30k-step CrowdMove
# probes: xi 0.1, 4 epochs, std 1 stayed in the empty stage (~15 % success); 0.3, 10 epochs, std 0.6
# passed 70 % there at 14.6k steps
goal_tolerance: 0.3
pedestrians: 4          # f_traj's slots: the nearest visible pedestrians as gait images
# curriculum (the paper's order): empty world, static obstacles, pedestrians; the last stage mixes
# the crowd arena with the quick table's own maps (world i gets stage[i % 4])
stages: [policy_empty, policy_obstacles, [policy_crowd, crossing, obstacles, paper5]]
success_threshold: 0.7  # stage change when the success rate exceeds this
success_window: 50      # over the last this many episodes
checkpoint_every: 25000 # steps (all envs together)
normalize_reward: true  # VecNormalize on rewards only (stats saved with every checkpoint)
optimizer: adam         # adam (SB3's default) | rmsprop (the paper's, with optimizer_eps)
optimizer_eps: 5.0e-5
eval_episodes: 5        # the export vs go_to_goal on eval_scenarios; 0: skip
log_std_init: -0.5      # the Gaussian's initial std 0.6 (SB3's default 1.0 explores too wildly to arrive early)
ppo: {learning_rate: 3.0e-4, n_steps: 256, batch_size: 256, n_epochs: 6, gamma: 0.99, gae_lambda: 0.95,
      clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
