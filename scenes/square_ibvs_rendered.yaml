# The standard 4-point task with C = (1/2 L + 1/2 L*)+ [6.86], measured from
# pixels: the camera's image is rendered headless (EGL) and the four dots'
# sub-pixel centroids are the features (docs/scene-format.md, "Measuring from
# pixels"), with a little image noise. Compare with square_ibvs_mean.yaml,
# the same task in ideal mode.
include: common/square_world.yaml
name: square_ibvs_rendered
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current, mode: rendered, pixel_noise: 2}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
stop:
  error_norm: 1.0e-4   # the noise leaves |s - s*| ~ 1e-4: the run stops once it is reached
  max_iterations: 1500
