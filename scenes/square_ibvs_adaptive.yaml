# IBVS on 4 points with ViSP's adaptive gain, as ViSP's tutorial
# tutorial-ibvs-4pts-plotter-gain-adaptive does it: C = L+ of the current
# points [6.82], lambda(0) = 4, lambda(inf) = 0.4, lambda'(0) = -30, evaluated
# on |L+ (s - s*)|_inf (vpServo), until |s - s*|^2 < 1e-4.
include: common/square_world.yaml
name: square_ibvs_adaptive
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: {adaptive: {l0: 4.0, linf: 0.4, slope0: 30.0, of: velocity}}
stop:
  error_norm: 1.0e-2
