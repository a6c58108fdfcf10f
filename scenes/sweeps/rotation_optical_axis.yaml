# The convergence domain of the five standard 4-point laws against the
# initial rotation about the optical axis (docs/sweeps.md): the camera starts
# at its desired pose turned by 0 to 180 degrees about its optical axis. IBVS
# retreats along the axis as the angle grows and fails near 180 degrees
# [CHA 98] (the four points then sit where their desired images are, turned
# by half a turn: s - s* passes through a local minimum); PBVS turns about
# the axis without retreating and converges at every angle.
name: rotation_optical_axis
seed: 1
scenes:
  - ../square_ibvs_current.yaml
  - ../square_ibvs_desired.yaml
  - ../square_ibvs_mean.yaml
  - ../square_pbvs_cto_thetau.yaml
  - ../square_pbvs_cstartc_thetau.yaml
initial_pose:
  axis: [0, 0, 1]          # the desired camera's optical axis
  angle_deg: {grid: [0, 180, 37]}
max_iterations: 1500
