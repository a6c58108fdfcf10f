# PBVS with the pose features measured by the carried camera: s = (c_t_o,
# thetaU of c*Rc) in the side camera's frame, C = I. With the exact L moved
# into the controlled camera's frame by [6.6], |e| decays by (1 - lambda dt)
# per iteration; a wrong transform would break that.
include: ../../../scenes/two_cameras_ibvs.yaml
name: side_camera_pbvs
sensors:
  - name: pose
    plugin: pose3d
    camera: side
    params: {object: target, translation: c_t_o}
controller:
  plugin: regulator
  params: {combination: identity}
  gain: 0.5
