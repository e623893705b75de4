# @package _global_
# The 2-core CPU run (< 30 min per policy; README: measured steps/s and wall time).
total_timesteps: 120000 # ewarenet ~96 steps/s measured on this CPU (crossing, shared load) -> ~21 min; crowdmove ~270 -> ~8 min
n_envs: 4
vec: dummy
image_size: [16, 16]    # gait images (the paper: 244 x 244)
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
ppo: {learning_rate: 3.0e-4, n_steps: 256, batch_size: 256, n_epochs: 4, gamma: 0.99, gae_lambda: 0.95,
      clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
