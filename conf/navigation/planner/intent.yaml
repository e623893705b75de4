# The intent-aware sampling planner (intent_planner.py): comfort spaces with C_i from intent.pt's
# emotion and view group, placed on intent.pt's predicted paths.
kind: intent_aware
predictor: intent
params: {horizon: 1.6, comfort_weight: 2.0}
