# Ablation: the observed windows continued at their mean velocity instead of intent.pt, C_i 0.986 m
# (no emotion, everyone counted as facing the robot). What the intent model's predictions add.
kind: intent_aware
predictor: constant_velocity
params: {horizon: 1.6, comfort_weight: 2.0}
