# IBVS on 4 points, C = L+ at s* with the desired depths Z* [6.77]-[6.79]
# (chapter Fig. 6.16).
include: common/square_world.yaml
name: square_ibvs_desired
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: desired}
controller:
  plugin: regulator
  params: {combination: desired}
  gain: 0.5
