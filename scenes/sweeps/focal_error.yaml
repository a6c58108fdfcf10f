# Robustness of C = L-hat*+ [6.79] (IBVS with the desired interaction
# matrix) to a focal-length error (docs/sweeps.md): the controller's model
# of the camera has fx, fy = the true ones times focal_scale, from 0.1 to 4,
# at the standard initial pose. results.csv's stability_min_eig_initial and
# stability_min_eig_least are the smallest eigenvalue of the symmetric part
# of L-hat*+ L_s [6.81] at the start and over the run: where it turns
# negative the sufficient condition stops holding; the outcome says where the
# runs actually fail (the condition is sufficient, not necessary).
name: focal_error
seed: 3
scenes:
  - ../square_ibvs_desired.yaml
model_errors:
  focal_scale: {grid: [0.1, 4, 40]}
max_iterations: 3000
