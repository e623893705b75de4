# Replayed crowd: the UCY zara01 scene, real tracks from zara01.csv (found as
# ewarenet/navigation/replay.py says). 40 s from t = 205 s, the file's busiest 40 s (up to 20
# people at once, 29 in all); they walk the pavement along x and the robot crosses it along y.
# Replayed pedestrians do not react to the robot; their emotions are sampled (crowd.emotions).
name: zara
dt: 0.1
max_steps: 400
arena: [-1, -1, 16, 13]
robot: {start: [6, 0.5], goal: [9, 10], jitter: 0.3}
crowd:
  replay: {file: zara01.csv, start_time: 205.0, speedup: 1.0}
