# Hybrid task (chapter Fig. 6.21): a sphere seen as a centred circle, s = (a,
# xg, yg) [6.88], fixes 3 dof (a pivot-ball link [6.89]); a secondary task
# moves the camera at a constant rotation speed on the 3 others. e = W+ e1 +
# (I - W+ W) e2 [6.92] with W = L (rank 3) and C = I [6.97]; the projector
# turns the secondary rotation into motions about the sphere's centre (vx, vy
# compensate wy, wx), so the image stays a centred circle once e1 has
# converged. The secondary motion never ends: the run goes the full 30 s and
# judges |e| at the end (at_convergence: false).
include: sphere_ibvs.yaml
name: sphere_hybrid
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: ball
    initial_cMo: {translation: [0.08, -0.06, 0.8], theta_u_deg: [10, -10, 30]}
    desired_cMo: {translation: [0, 0, 0.5]}
controller:
  plugin: hybrid
  params: {secondary: velocity, secondary_velocity: [0, 0, 0, 0.05, 0.05, 0.05]}
  gain: 0.5
stop:
  error_norm: 1.0e-4
  max_iterations: 750
  at_convergence: false
