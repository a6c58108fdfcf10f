# The combination C of the 4-point IBVS law and the depth model of its
# interaction matrix, varied as plugin parameters (docs/sweeps.md, "params"):
# C = L-hat+ with L at the current features (current) or at the desired ones
# (desired), or the mean of the two [6.86], each with the points' depths
# Z measured now (current) or those of the desired pose (desired), against
# the initial rotation about the optical axis, 0 to 180 degrees: six laws,
# each its own curve in convergence_domain.png. The figures are in
# docs/sweeps.md, "Shipped sweeps".
name: combination_depth
seed: 1
scenes:
  - ../square_ibvs_mean.yaml
params:
  controller.combination: {values: [current, desired, mean]}
  p.depth: {values: [current, desired]}
initial_pose:
  axis: [0, 0, 1]
  angle_deg: {grid: [0, 180, 19]}
max_iterations: 3000
