# IBVS on 4 points, C = L+ at the current features with their true depths
# [6.82]-[6.83] (chapter Fig. 6.17).
include: common/square_world.yaml
name: square_ibvs_current
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
