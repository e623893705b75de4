# @package _global_
# The quick table for a 2-core CPU (README: measured wall time there).
scenarios: [crossing, obstacles, paper5]
methods: [go_to_goal, social_force, rrt, prm, constant_velocity, intent_cv_paths, intent_uniform, intent]
episodes: 5
