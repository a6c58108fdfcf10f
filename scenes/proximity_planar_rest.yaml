# The planar rest of the chapter's Fig. 6.23 [6.103]-[6.106]: four
# rangefinders on a tool, parallel to its z axis at (+-0.04, +-0.04, 0),
# bring the tool parallel to a tilted wall at 0.10 m. s = the four distances
# along the beams (the host's ray casts against the wall, a box), s* = 0.10 m
# each; L of each beam for a plane of any orientation with the normal the ray
# cast returns (proximity's `normal: hit`), which at rest is [6.105].
#
# The tool frame rides on the controlled free-flying camera, 2 cm ahead of it
# and 3 cm to its side; the host moves L into the camera's frame by [6.6].
# The four distances constrain 3 dof only (distance and the two tilts): L has
# rank 3 and at rest its kernel is (v_x, v_y, omega_z) of the tool [6.106].
# That zero singular value is by design; the regulator's default
# `singular: stop` would refuse it (rank 3 < 4 rows), so the law is damped
# least squares (`singular: damp`, mu = 0.01 sigma_max), which leaves the
# free dof alone and converges: e stays in the range of L (the four hits of
# a plane satisfy d0 - d1 + d2 - d3 = 0 for a parallelogram of parallel
# beams). The camera then moves nearly straight along the wall's normal.
# The desired pose below is one of the poses at rest (the camera parallel to
# the wall, the tool 0.10 m from it); the run reaches another, shifted along
# the wall and turned about its normal.
name: proximity_planar_rest
seed: 1
world:
  bodies:
    - name: wall
      pose: {translation: [0.2, -0.1, 0.5], rpy_deg: [25, -15, 10]}
      shape: {type: box, size: [0.8, 0.8, 0.02]}
targets: []
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: wall
    # The wall's far face z = -0.01 is 0.12 m in front of the camera at the
    # desired pose: 0.10 m from the tool, 2 cm ahead of the camera.
    initial_cMo: {translation: [0.03, -0.02, 0.35], theta_u_deg: [15, -12, 30]}
    desired_cMo: {translation: [0, 0, 0.13]}
frames:
  - name: tool
    mount: {body: camera, pose: {translation: [0.0, 0.03, 0.02]}}
sensors:
  - name: prox
    plugin: proximity
    frame: tool
    params:
      origins: [0.04, 0.04, 0, -0.04, 0.04, 0, -0.04, -0.04, 0, 0.04, -0.04, 0]
      directions: [0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1]
      min_range: 0.02
      max_range: 1.0
      normal: hit
controller:
  plugin: regulator
  params: {combination: current, singular: damp, damping: 0.01}
  gain: 0.5
timing:
  control_period: 0.04
  physics_step: 0.001
stop:
  error_norm: 1.0e-6
  max_iterations: 3000
