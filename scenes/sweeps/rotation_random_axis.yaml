# The convergence domain of the five standard 4-point laws against a random
# initial rotation (docs/sweeps.md): the camera starts from its desired pose
# orbited about the target's centre (which stays on the optical axis, 0.75 m
# away) by an angle drawn uniformly in [0, 180] degrees about an axis drawn
# uniformly on the sphere. The same 100 starts for every law. The IBVS laws
# lose points out of the image or end in a local minimum as the angle grows;
# PBVS may lose the target out of view while it turns.
name: rotation_random_axis
seed: 2
scenes:
  - ../square_ibvs_current.yaml
  - ../square_ibvs_desired.yaml
  - ../square_ibvs_mean.yaml
  - ../square_pbvs_cto_thetau.yaml
  - ../square_pbvs_cstartc_thetau.yaml
samples: 100
initial_pose:
  about: target
  axis: random
  angle_deg: {uniform: [0, 180]}
max_iterations: 1500
