# The square seen in rendered mode while a small box slides across the line
# of sight of one of its dots: the dot disappears from the image, the point
# is invalid (never guessed) and the run stops with feature_lost.
seed: 1
world:
  bodies:
    - name: target
      pose: {translation: [0, 0, 0]}
      shape: {type: box, size: [0.3, 0.3, 0.001]}
    - name: occluder    # 0.3 m in front of the plate, moving +x: over the dot (-0.1, 0.1) after about 1 s
      pose: {translation: [-0.2, 0.06, -0.3]}
      shape: {type: box, size: [0.04, 0.04, 0.01]}
      motion: {linear: [0.1, 0, 0]}
      colour: [0.3, 0.6, 0.3]
targets:
  - name: square
    body: target
    points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.02, -0.02, 0.8], theta_u_deg: [0, 0, 5]}
    desired_cMo: {translation: [0, 0, 0.75]}
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, mode: rendered}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
timing:
  control_period: 0.04
  physics_step: 0.001
stop:
  error_norm: 1.0e-9
  max_iterations: 150
