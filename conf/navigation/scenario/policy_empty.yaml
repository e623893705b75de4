# The policy's curriculum, stage 1: an empty 8 m arena, start and goal in two different cells of a
# 6 x 6 grid (the paper's training maps), a short episode.
name: policy_empty
dt: 0.1
max_steps: 200
arena: [-4, -4, 4, 4]
robot: {grid: 6, start: [-3, 0], goal: [3, 0]}    # start / goal: the nominal pair (unused with grid)
