# Robustness of eye-in-hand IBVS on the 6-R arm (arm_ibvs_square.yaml) to an
# error of the controller's kinematic model (docs/sweeps.md, "Model errors
# of an arm"): its link lengths scaled by 0.25 to 2.5, its joint readings
# off by up to 5 degrees (a draw per joint, 4 draws per length scale). The
# figures are in docs/sweeps.md, "Shipped sweeps".
name: arm_kinematics
seed: 1
scenes:
  - ../arm_ibvs_square.yaml
samples: 4
model_errors:
  link_length_scale: {grid: [0.25, 2.5, 10]}
  joint_offset_deg: {uniform: [-5, 5]}
max_iterations: 3000
