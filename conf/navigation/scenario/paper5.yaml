# Our analogue of the EWareNet paper's test scenario 5, not the paper's map (its figure is empty):
# a 20 m square with eight static blocks (two of them on the robot's straight line), 20
# pedestrians in four crossing flows, the robot from one corner to the opposite one. The paper's
# scenario 5 is the smaller of its two (robot paths of 150-220 m over 2.6-3.6 min there); ours
# stays cheap to simulate. Seeded per episode: robot start and goal (jitter), block positions
# (obstacle_jitter), the pedestrians' starts, goals, paces and emotions.
name: paper5
dt: 0.1
max_steps: 600
arena: [-10, -10, 10, 10]
obstacle_jitter: 0.5
obstacles:            # off the flows' lanes (social-force walkers stall against a block head-on)
  - [[-6.5, -6.5], [-4.5, -6.5], [-4.5, -4.5], [-6.5, -4.5]]
  - [[-3.5, -3.5], [-2.5, -3.5], [-2.5, -2.5], [-3.5, -2.5]]
  - [[2.5, 2.5], [3.5, 2.5], [3.5, 3.5], [2.5, 3.5]]
  - [[4.5, 4.5], [6.5, 4.5], [6.5, 6.5], [4.5, 6.5]]
  - [[-6.5, 4], [-4.5, 4], [-4.5, 6], [-6.5, 6]]
  - [[4.5, -6], [6.5, -6], [6.5, -4], [4.5, -4]]
  - [[2.5, -8], [3.5, -8], [3.5, -7], [2.5, -7]]
  - [[-3.5, 7], [-2.5, 7], [-2.5, 8], [-3.5, 8]]
robot: {start: [-8.5, -8.5], goal: [8.5, 8.5], jitter: 0.8}
crowd:
  n: 20
  flows:
    - {start: [-9.5, -1.5, -7.5, 1.5], goal: [7.5, -1.5, 9.5, 1.5]}
    - {start: [7.5, -1.5, 9.5, 1.5], goal: [-9.5, -1.5, -7.5, 1.5]}
    - {start: [-1.5, -9.5, 1.5, -7.5], goal: [-1.5, 7.5, 1.5, 9.5]}
    - {start: [-1.5, 7.5, 1.5, 9.5], goal: [-1.5, -9.5, 1.5, -7.5]}
