"""The paper's learned navigation policy (PPO, stable-baselines3) and the CrowdMove baseline: the
only part of ``ewarenet.navigation`` that imports torch and stable_baselines3 (never the training
package; ``tests/test_navigation_imports.py`` guards it).

- ``actions``: PPO's actions in [-1, 1]^2 -> the robot's ``[v, w]``;
- ``observation``: the policy's inputs (comfort-shaped scans, f_traj's gait images, goal,
  velocity, position), numpy;
- ``world_wrappers``: fixed pedestrian slots, the robot's position, scenario switching;
- ``vec_env``: ``make_vec_env`` / ``set_scenario``, the intent model called once per step for all
  worlds;
- ``features``: the SB3 features extractors (f_enc, f_traj) and ``policy_kwargs``;
- ``curriculum``: the curriculum and reward-term callbacks.

Import the submodules (this package imports nothing itself, so the room stays torch-free unless a
policy module is used).
"""
