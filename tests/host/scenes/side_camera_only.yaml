# Only the carried camera sees the target: its L, moved into the controlled
# camera's frame by [6.6], must still drive the controlled camera to its
# desired pose.
include: ../../../scenes/two_cameras_ibvs.yaml
name: side_camera_only
sensors:
  - name: q
    plugin: camera_points
    camera: side
    params: {target: square, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
