# The CrowdMove baseline: CrowdMove's own scan encoder (32x5/2, 32x3/2, FC 256) and the same action
# network on raw scans, no f_traj, no emotion term r_e; no intent model.
name: crowdmove
sizes: {}
