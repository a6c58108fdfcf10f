# Two cameras on one rigid body: the controlled camera and a second one
# carried 0.12 m to its side, turned 8 deg towards the target. Each camera_points
# sensor gives L in its own frame; the host moves both into the controlled
# camera's frame with the twist transform [6.6] and stacks them (16 x 6), and
# the regulator servos the stack with C = (1/2 L + 1/2 L*)+ [6.86].
include: common/square_world.yaml
name: two_cameras_ibvs
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}
    desired_cMo: {translation: [0, 0, 0.75]}
  - name: side
    intrinsics: {fx: 600, fy: 600, cx: 320, cy: 240, width: 640, height: 480}
    mount: {body: camera, pose: {translation: [0.12, 0, 0], rpy_deg: [0, -8, 0]}}
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current}
  - name: q
    plugin: camera_points
    camera: side
    params: {target: square, depth: current}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
