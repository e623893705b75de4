# The policy's curriculum, stage 2: the 8 m arena with four pillars and a wall (shifted per episode),
# start and goal in two different cells of a 6 x 6 grid.
name: policy_obstacles
dt: 0.1
max_steps: 250
arena: [-4, -4, 4, 4]
obstacles:
  - [[-2.2, 1.2], [-1.4, 1.2], [-1.4, 2.0], [-2.2, 2.0]]
  - [[1.4, 1.2], [2.2, 1.2], [2.2, 2.0], [1.4, 2.0]]
  - [[-2.2, -2.0], [-1.4, -2.0], [-1.4, -1.2], [-2.2, -1.2]]
  - [[1.4, -2.0], [2.2, -2.0], [2.2, -1.2], [1.4, -1.2]]
  - [[-0.15, -0.8], [0.15, -0.8], [0.15, 0.8], [-0.15, 0.8]]
obstacle_jitter: 0.3
robot: {grid: 6, start: [-3, 0], goal: [3, 0]}    # start / goal: the nominal pair (unused with grid)
