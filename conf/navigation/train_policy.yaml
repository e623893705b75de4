# python -m ewarenet.navigation.train_policy policy=ewarenet|crowdmove [budget=quick|full] [key=value ...]
# The PPO navigation policy (ewarenet/navigation/train_policy.py).
defaults:
  - policy: ewarenet    # ewarenet (intent-shaped scans + gait images) | crowdmove (raw scans)
  - budget: quick       # quick (this 2-core CPU, < 30 min) | full (a GPU or many cores)
  - _self_

artifact: null          # intent.pt (ewarenet only); null: the newest ${outputs}/**/export/intent.pt
gait_library: null      # the bodies' gait library; null: gait_library.npz next to the artifact
outputs: outputs        # where the training runs are (default artifact, resume=true)
body_fps: 30            # the bodies' frame rate (resampled to the artifact's fps by the intent model)
window: null            # gait window in frames at body_fps; null: the shortest covering the artifact's T_obs
seed: 0
threads: 1              # torch threads
resume: false           # true: the newest run of this policy; or a run directory / checkpoint .zip
world_overrides: {}     # scenario keys for every training world, e.g. {max_steps: 300}
slots: 16               # pedestrian slots kept per world (the nearest visible first)
observation: {}         # further policy.observation.ObservationConfig fields, e.g. {poses: 18, comfort_threshold: 0.7}
eval_scenarios: [crossing, obstacles, paper5]   # after training: the export vs go_to_goal (the quick table's)

hydra:
  run:
    dir: ${policy_run_dir:${resume},${outputs},${policy.name}}
  output_subdir: null
  job:
    chdir: false
