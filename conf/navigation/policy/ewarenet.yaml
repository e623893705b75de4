# The paper's policy: f_traj (gait images of 18 observed + predicted poses per pedestrian) and
# f_enc (the three scans with every detected pedestrian's returns shaped by its comfort space, on
# its present and intent.pt-predicted positions), f_act on both, the goal and the velocity.
# Reward r_g + r_c + r_w + r_e. Reads intent.pt and the gait library (artifact=, gait_library=).
name: ewarenet
sizes: {}               # features.policy_kwargs sizes, e.g. {lidar_features: 256, hidden: 128, traj_channels: [8, 16]}
