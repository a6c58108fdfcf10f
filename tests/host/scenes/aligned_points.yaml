# Three aligned points: L of [6.16] stacked for them has rank < 6 (the points
# lie on a line in the image): a singular task that the run must report.
include: ../../../scenes/common/square_world.yaml
name: aligned_points
targets:
  - name: line3
    body: target
    points: [[-0.1, 0, 0], [0, 0, 0], [0.1, 0, 0]]
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: line3, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
