# The blind baseline: turn to the goal, drive (planners.GoToGoal).
kind: go_to_goal
params: {gain: 2.0}
