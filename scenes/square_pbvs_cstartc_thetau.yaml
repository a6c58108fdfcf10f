# PBVS with s = (c*_t_c, thetaU of c*Rc) and C = I [6.67], [6.71]
# (chapter Fig. 6.12): the camera moves on a straight line.
include: common/square_world.yaml
name: square_pbvs_cstartc_thetau
sensors:
  - name: pose
    plugin: pose3d
    camera: camera
    params: {object: target, translation: cstar_t_c}
controller:
  plugin: regulator
  params: {combination: identity}
  gain: 0.5
