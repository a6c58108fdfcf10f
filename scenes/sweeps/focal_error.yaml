# Robustness of C = L-hat*+ [6.79] (IBVS with the desired interaction
# matrix) to a focal-length error (docs/sweeps.md): the controller's model
# of the camera has fx, fy = the true ones times focal_scale, from 0.02 to 10,
# from a start near the desired pose (10 degrees about the optical axis, a few
# centimetres off), where the condition holds for the exact model. results.csv's stability_min_eig_initial and
# stability_min_eig_least are the smallest eigenvalue of the symmetric part
# of L-hat*+ L_s [6.81] at the start and over the run: where it turns
# negative the sufficient condition stops holding; the outcome says where the
# runs actually fail (the condition is sufficient, not necessary: here it
# holds from about 0.4 to 3, the runs converge well beyond, and past about
# 6.6 they run out of iterations, the too long model focal length dividing
# the law's gain).
name: focal_error
seed: 3
scenes:
  - ../square_ibvs_desired.yaml
initial_pose:
  axis: [0, 0, 1]
  angle_deg: 10
  translation: [0.02, -0.01, -0.05]
model_errors:
  focal_scale: {grid: [0.02, 10, 100]}
max_iterations: 3000
