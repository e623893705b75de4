# A reactive robot: itself a social-force agent (goal pull, the people seen, obstacle edges), its
# wished velocity turned into (v, w) (reactive.SocialForceRobot).
kind: social_force
params: {B: 0.3}
