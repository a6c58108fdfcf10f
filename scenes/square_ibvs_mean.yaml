# IBVS on 4 points, C = (1/2 L + 1/2 L*)+ [6.86] (chapter Fig. 6.18).
include: common/square_world.yaml
name: square_ibvs_mean
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
