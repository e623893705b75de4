# The paper's PRM baseline: a roadmap of the static map (OMPL PRM, 300 milestones, built once per
# map), its edges re-checked against the people seen at every replan, Dijkstra, pure pursuit.
kind: prm
params: {milestones: 300, replan_every: 0.5, margin: 0.15}
