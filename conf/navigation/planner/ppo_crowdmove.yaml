# The CrowdMove baseline (raw scans, no f_traj, no r_e): policy.pt from
# `python -m ewarenet.navigation.train_policy policy=crowdmove`; path null: the newest
# outputs/navigation_policy/crowdmove/**/export/policy.pt.
kind: learned
params: {path: null, policy: crowdmove}
label: "PPO (CrowdMove)"
