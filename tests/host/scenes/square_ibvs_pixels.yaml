# The 4-point task with the features in pixels [6.17]-[6.19]: L_px = K L_x.
include: ../../../scenes/square_ibvs_current.yaml
name: square_ibvs_pixels
sensors:
  - name: p
    plugin: camera_points
    camera: camera
    params: {target: square, depth: current, units: pixels}
