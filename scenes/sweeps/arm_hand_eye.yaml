# Robustness of eye-in-hand IBVS on the 6-R arm (arm_ibvs_square.yaml,
# C = (1/2 J_s + 1/2 J_s*)+ in joint space) to a hand-eye calibration error
# (docs/sweeps.md, "Model errors of an arm"): the controller's pose of the
# camera on the flange is the true one turned about the optical axis by
# 0 to 180 degrees, and shifted by 1 cm. results.csv's
# stability_min_eig_initial is the smallest eigenvalue of the symmetric part
# of the closed loop's product (J J-hat+ D) L [6.68] at the start: where it
# turns negative the sufficient condition stops holding; the outcome says
# where the runs fail. The figures are in docs/sweeps.md, "Shipped sweeps".
name: arm_hand_eye
seed: 1
scenes:
  - ../arm_ibvs_square.yaml
model_errors:
  hand_eye:
    axis: [0, 0, 1]
    angle_deg: {grid: [0, 180, 19]}
    translation: [0.01, 0, 0]
max_iterations: 3000
