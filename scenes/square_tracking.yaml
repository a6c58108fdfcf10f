# Target tracking [6.101]-[6.102]: the square translates at a constant 5 cm/s
# (scripted motion, world frame). The plain law v = -lambda L+ e lags behind
# with a constant drag error ~ |ds/dt| / lambda; the tracking controller adds
# an estimate of the target's contribution de/dt: the Kalman-filtered estimate
# of [6.102] (estimator: kalman), or the integral term of [6.101] (estimator:
# integral), or none (the plain law, for comparison).
include: common/square_world.yaml
name: square_tracking
world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0]}
      shape: {type: box, size: [0.3, 0.3, 0.005]}
      motion: {linear: [0.05, 0.0, 0.0]}
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current}
controller:
  plugin: tracking
  params: {estimator: kalman, combination: current}
  gain: 0.5
stop:
  error_norm: 1.0e-4
  max_iterations: 2000
  at_convergence: false
