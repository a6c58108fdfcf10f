# The standard 4-point positioning task of the visual-servoing tutorials:
# a square of side 0.2 m, points at (+-0.1, +-0.1, 0) in the target frame.
# Desired pose cdMo: t = (0, 0, 0.75) m, no rotation; initial pose cMo:
# t = (0.15, -0.1, 1.0) m, theta*u = (10, -10, 50) deg (a rotation vector).
# The plate is 1 mm thick: rendered, the points are dots painted on its faces,
# 0.5 mm from the target's points (its mid-plane), which a pose estimated
# from pixels sees (docs/scene-format.md, "Measuring from pixels").
seed: 1
world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0]}
      shape: {type: box, size: [0.3, 0.3, 0.001]}
targets:
  - name: square
    body: target
    points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}
    desired_cMo: {translation: [0, 0, 0.75]}
timing:
  control_period: 0.04
  physics_step: 0.001
stop:
  error_norm: 1.0e-6
  max_iterations: 3000
