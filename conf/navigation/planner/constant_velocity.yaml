# A robot without the intent model: the observed windows continued at their mean velocity, one
# emotion-free C_i = 0.986 m for everyone, counted as facing the robot (v_g = 1).
kind: intent_aware
predictor: constant_velocity
params: {horizon: 1.6, comfort_weight: 2.0}
