# @package _global_
# The quick table for a 2-core CPU (README: its wall time): five scenarios, 5 episodes each; no
# replay (their crowd files are not in the repository)
scenarios: [corridor, crossing, obstacles, dense, paper5]
methods: [go_to_goal, social_force, rrt, prm, constant_velocity, intent_cv_paths, intent_uniform, intent]
episodes: 5
