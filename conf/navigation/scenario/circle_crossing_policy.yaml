# CrowdNav's circle crossing (circle_crossing.yaml) seen through the learned policies' own lidar
# (180 degrees, 6 m, the world's default, which they were trained on; policy.pt cannot read another
# sensor's scans): the PPO rows beside CrowdNav's. Everything else as circle_crossing.
name: circle_crossing_policy
dt: 0.1
max_steps: 250
arena: [-6, -6, 6, 6]
robot: {radius: 0.3, v_max: 1.0, start: [0, -4], goal: [0, 4], jitter: 0.0}
lidar: {fov_deg: 180, range: 6.0}
crowd:
  n: 5
  radius: 0.3
  model: orca
  layout: circle
  layout_size: 4.0
  layout_noise: 0.5
  at_goal: stop
  reacts_to_robot: false
  speed: {happy: 1.0, sad: 1.0, angry: 1.0, neutral: 1.0}
  speed_jitter: 0.0
