# Replayed crowd: the UCY university scene (students003), real tracks from univ_students003.csv
# (found as ewarenet/navigation/replay.py says). 40 s from t = 70 s, the file's busiest 40 s (up
# to 52 people at once, 134 in all); the robot crosses the square from south to north.
# Replayed pedestrians do not react to the robot; their emotions are sampled (crowd.emotions).
name: univ
dt: 0.1
max_steps: 400
arena: [-1, -1, 16, 15]
robot: {start: [7, 0.5], goal: [9, 13.5], jitter: 0.3}
crowd:
  replay: {file: univ_students003.csv, start_time: 70.0, speedup: 1.0}
