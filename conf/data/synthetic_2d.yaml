# The synthetic emotional walkers seen by a camera: every view (random angle within its view group
# in training) projected onto the image plane, x and y pointing down, C = 2. Trains the emotion
# network for 2D gaits such as PoseTrack's:
#   python train.py data=posetrack data@ecn.data=synthetic_2d
defaults:
  - synthetic
  - _self_
name: synthetic_2d
projection: 2d
channels: 2
