# The CrowdMove baseline: the same lidar encoder and action network on raw scans, no f_traj, no
# emotion term r_e; no intent model.
name: crowdmove
sizes: {}
