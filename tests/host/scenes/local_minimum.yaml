# A desired image taught on another object: s* is the image of a 0.2 x 0.12 m
# rectangle seen from 0.75 m, but the camera observes the 0.2 m square. No pose
# of the camera gives s = s*: IBVS with C = L+ (current) comes to rest where
# s - s* lies in Ker L+ [6.85], with s != s*: a local minimum.
include: ../../../scenes/common/square_world.yaml
name: local_minimum
targets:
  - name: square
    body: target
    points: [[-0.1, -0.1, 0], [0.1, -0.1, 0], [0.1, 0.1, 0], [-0.1, 0.1, 0]]
  - name: taught
    body: target
    points: [[-0.1, -0.06, 0], [0.1, -0.06, 0], [0.1, 0.06, 0], [-0.1, 0.06, 0]]
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, desired_target: taught, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
