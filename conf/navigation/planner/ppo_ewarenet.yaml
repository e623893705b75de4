# The paper's PPO policy (ewarenet/navigation/policy/planner.py): policy.pt from
# `python -m ewarenet.navigation.train_policy policy=ewarenet`; path null: the newest
# outputs/navigation_policy/ewarenet/**/export/policy.pt. Reads intent.pt like training did.
kind: learned
params: {path: null, policy: ewarenet}
label: "PPO (EWareNet)"
