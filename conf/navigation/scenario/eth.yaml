# Replayed crowd: the ETH (BIWI) scene, real tracks from eth.csv (frame,ped,x,y in metres; found as
# ewarenet/navigation/replay.py says: $EWARENET_CROWDS, <repo>/data/crowds or
# <repo>/../shared/data/crowds). 40 s from t = 662 s, the file's busiest 40 s (up to 27 people at
# once, 58 in all); they walk mostly along x and the robot crosses their stream along y.
# Replayed pedestrians do not react to the robot; their emotions are sampled (crowd.emotions).
name: eth
dt: 0.1
max_steps: 400
arena: [-8, -4, 14, 14]
robot: {start: [6, 1], goal: [8, 11], jitter: 0.5}
crowd:
  replay: {file: eth.csv, start_time: 662.0, speedup: 1.0}
