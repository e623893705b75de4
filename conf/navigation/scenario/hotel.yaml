# Replayed crowd: the ETH (BIWI) hotel scene, real tracks from hotel.csv (found as
# ewarenet/navigation/replay.py says). 40 s from t = 635 s, the file's busiest 40 s (up to 18
# people at once, 46 in all); they walk mostly along y and the robot crosses diagonally.
# Replayed pedestrians do not react to the robot; their emotions are sampled (crowd.emotions).
name: hotel
dt: 0.1
max_steps: 400
arena: [-4, -11, 5, 5]
robot: {start: [-2.5, -7], goal: [4, 2], jitter: 0.3}
crowd:
  replay: {file: hotel.csv, start_time: 635.0, speedup: 1.0}
