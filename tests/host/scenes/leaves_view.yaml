# PBVS with s = (c*_t_c, thetaU) [6.54]: the camera goes straight to its
# desired pose whatever the image does (chapter Fig. 6.12), and here the
# target leaves the field of view on the way: a rotation of 170 deg about the
# optical axis with the target off-centre sweeps it out of the image. A
# camera_points sensor with role secondary only watches the square; losing one
# of its points stops the run.
include: ../../../scenes/common/square_world.yaml
name: leaves_view
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.2, 0.0, 0.8], theta_u_deg: [0, 0, 170]}
    desired_cMo: {translation: [0, 0, 0.75]}
sensors:
  - name: pose
    plugin: pose3d
    camera: camera
    params: {object: target, translation: cstar_t_c}
  - name: p
    plugin: camera_points
    camera: camera
    role: secondary
    params: {target: square}
controller:
  plugin: regulator
  params: {combination: identity}
  gain: 0.5
