# Our analogue of the EWareNet paper's test scenario 6, not the paper's map (its figure is empty):
# bigger and denser than paper5 as the paper's scenario 6 is (robot paths of 225-265 m over
# 7-9.5 min there). A 30 m square split by two long walls into a north hall, a 4 m wide middle
# corridor and a south hall, doors at both ends of each wall, blocks in the halls; 40 pedestrians:
# a flow each way along the corridor and each hall, one from hall to hall through each door. The robot
# goes from the south-west corner to the north-east one, through a door. Seeded per episode as
# paper5 is (start, goal, block positions, the pedestrians and their emotions).
name: paper6
dt: 0.1
max_steps: 1200
arena: [-15, -15, 15, 15]
obstacle_jitter: 0.4
obstacles:
  # walls of the middle corridor (y in [-2, 2]), leaving 3 m doors at x in [-15, -12] and [12, 15]
  - [[-12, 2], [12, 2], [12, 2.4], [-12, 2.4]]
  - [[-12, -2.4], [12, -2.4], [12, -2], [-12, -2]]
  # blocks between the halls' lanes (y in [7.5, 9.5] and [-9.5, -7.5]): a social-force walker
  # stalls against a block in its lane
  - [[-9, 7.5], [-7, 7.5], [-7, 9.5], [-9, 9.5]]
  - [[-1, 7.5], [1, 7.5], [1, 9.5], [-1, 9.5]]
  - [[7, 7.5], [9, 7.5], [9, 9.5], [7, 9.5]]
  - [[-9, -9.5], [-7, -9.5], [-7, -7.5], [-9, -7.5]]
  - [[-1, -9.5], [1, -9.5], [1, -7.5], [-1, -7.5]]
  - [[7, -9.5], [9, -9.5], [9, -7.5], [7, -7.5]]
robot: {start: [-13, -13], goal: [13, 13], jitter: 0.8}
crowd:
  n: 40
  flows:
    - {start: [-14, -1.5, -11, 1.5], goal: [11, -1.5, 14, 1.5]}      # along the corridor, east
    - {start: [11, -1.5, 14, 1.5], goal: [-14, -1.5, -11, 1.5]}      # and west
    - {start: [-14, 11, -11, 14], goal: [11, 11, 14, 14]}            # the north hall, east
    - {start: [11, 4, 14, 6], goal: [-14, 4, -11, 6]}                # and west
    - {start: [-14, -14, -11, -11], goal: [11, -14, 14, -11]}        # the south hall, east
    - {start: [11, -6, 14, -4], goal: [-14, -6, -11, -4]}            # and west
    - {start: [12.3, -14, 14.7, -11], goal: [12.3, 11, 14.7, 14]}    # south to north through the east door
    - {start: [-14.7, 11, -12.3, 14], goal: [-14.7, -14, -12.3, -11]}  # north to south through the west door
