# The paper's RRT baseline (Vega et al. 2019 style): OMPL RRT in the plane around the obstacles and
# the people seen now, replanned every 0.5 s or when the path ahead is blocked, pure pursuit.
kind: rrt
params: {time_budget: 0.02, replan_every: 0.5, margin: 0.15}
