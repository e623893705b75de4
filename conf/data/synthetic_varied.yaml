# Synthetic emotional walkers meant for transfer to real gaits (EWalk, STEP): the style table
# grounded in published gait measurements (style: grounded) and every gait passed through a
# randomised capture (capture: varied): Kinect-like, retargeted-mocap-like and EWalk-like
# skeletons, joint placement, body pitch, frame rate and clock errors, tracking noise, dropped
# joints (interpolated, masked), heading, turns and speed changes (ewarenet/data/capture.py). Gaits are
# random windows of 18-75 frames (EWalk: 26-75; STEP's CVAE samples: 18), looped to gait_length.
# Same size as conf/data/synthetic.yaml; the walkers and styles of a seed are those of
# style=grounded without capture (the capture draws from its own stream).
defaults:
  - synthetic
  - _self_
name: synthetic_varied
source:
  style: grounded       # default | grounded (ewarenet/data/synthetic.py, "Grounded style")
  capture: varied       # null = off; varied; or a mapping of knobs, e.g. {fps_error: 0.0, noise: 0.5}
  min_frames: 18
