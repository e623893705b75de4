# @package _global_
# The 2-core CPU run (< 30 min per policy; README: measured steps/s and wall time).
total_timesteps: 150000
n_envs: 4
vec: dummy
image_size: [16, 16]    # gait images (the paper: 244 x 244)
pedestrians: 4          # pedestrian slots the policy reads
stages: [empty, obstacles, crossing]   # curriculum: empty world, static obstacles, pedestrians
success_threshold: 0.8  # stage change at this success rate
success_window: 50      # over the last this many episodes
checkpoint_every: 25000 # steps (all envs together)
normalize_reward: true  # VecNormalize on rewards only (stats saved with every checkpoint)
optimizer: adam         # adam (SB3's default) | rmsprop (the paper's, with optimizer_eps)
optimizer_eps: 5.0e-5
eval_episodes: 5        # the export vs go_to_goal on eval_scenarios; 0: skip
ppo: {learning_rate: 3.0e-4, n_steps: 256, batch_size: 256, n_epochs: 4, gamma: 0.99, gae_lambda: 0.95,
      clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5, max_grad_norm: 0.5}
