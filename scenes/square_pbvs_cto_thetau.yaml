# PBVS with s = (c_t_o, thetaU of c*Rc) and C = I [6.67], [6.70]
# (chapter Fig. 6.11): the target origin moves on a straight line in the image.
include: common/square_world.yaml
name: square_pbvs_cto_thetau
sensors:
  - name: pose
    plugin: pose3d
    camera: camera
    params: {object: target, translation: c_t_o}
controller:
  plugin: regulator
  params: {combination: identity}
  gain: 0.5
