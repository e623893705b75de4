# The policy's curriculum, stage 3: the obstacle arena with six pedestrians on two crossing flows
# (emotions drawn evenly; the robot is invisible to them), start and goal in two cells of a 6 x 6 grid.
name: policy_crowd
dt: 0.1
max_steps: 300
arena: [-4, -4, 4, 4]
obstacles:
  - [[-2.2, 1.2], [-1.4, 1.2], [-1.4, 2.0], [-2.2, 2.0]]
  - [[1.4, 1.2], [2.2, 1.2], [2.2, 2.0], [1.4, 2.0]]
  - [[-2.2, -2.0], [-1.4, -2.0], [-1.4, -1.2], [-2.2, -1.2]]
  - [[1.4, -2.0], [2.2, -2.0], [2.2, -1.2], [1.4, -1.2]]
obstacle_jitter: 0.3
robot: {grid: 6, start: [-3, 0], goal: [3, 0]}    # start / goal: the nominal pair (unused with grid)
crowd:
  n: 6
  # the robot is invisible to this crowd (as in CrowdNav's training and the replays): the policy must
  # keep clear of people itself instead of learning that they step aside
  reacts_to_robot: false
  flows:
    - {start: [-4, -0.8, -3, 0.8], goal: [3, -0.8, 4, 0.8]}
    - {start: [-0.8, -4, 0.8, -3], goal: [-0.8, 3, 0.8, 4]}
