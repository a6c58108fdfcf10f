# Regulates the centroid of a square to the image centre with the
# out-of-tree example_centroid sensor: 2 features, 6 velocities (the task
# is under-determined; the pseudo-inverse gives the least-norm twist).
# Run with SERVOSIM_PLUGIN_PATH pointing at the example's build/plugins.
#
# It converges: |e| starts at |(0.05, -0.03)| = 0.058 and decays about as
# exp(-lambda t), so it is below the default stop.error_norm 1e-6 after
# ln(0.058 / 1e-6) / 0.5 = 22 s, 550 iterations of 0.04 s: max_iterations
# leaves room for the model's approximation (L at the mean depth).
name: example_centroid
world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0]}
targets:
  - name: square
    body: target
    points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.05, -0.03, 1.0]}
    desired_cMo: {translation: [0, 0, 1.0]}
sensors:
  - name: centroid
    plugin: example_centroid
    camera: camera
    params: {target: square}
controller:
  plugin: regulator
  gain: 0.5
stop:
  max_iterations: 1500
