# One image point: s = (x, y), 2 constraints, a class-4 virtual link, the
# annulate linear of Fig. 6.20: free translation along the point's projection
# ray, free rotations about the 3-D point (tests/host/analysis_test.cpp).
include: ../../../scenes/common/square_world.yaml
name: analysis_single_point
targets:
  - name: dot
    body: target
    points: [[0.05, -0.03, 0]]
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: dot, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
