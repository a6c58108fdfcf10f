# IBVS on the 4 edges of the square as image lines, s = (rho_i, theta_i)
# [6.27] with L [6.31] at the true depths, C = (1/2 L + 1/2 L*)+ [6.86].
# The edges are those of the square of common/square_world.yaml (same
# initial and desired poses as the 4-point scenes), each directed from one
# corner to the next: camera_lines keeps that direction, so rho never changes
# sign and theta - theta* stays in (-pi, pi]. 4 lines, 8 features, rank 6.
include: common/square_world.yaml
name: lines_ibvs
targets:
  - name: edges
    body: target
    segments:
      - [[-0.1, -0.1, 0], [0.1, -0.1, 0]]
      - [[0.1, -0.1, 0], [0.1, 0.1, 0]]
      - [[0.1, 0.1, 0], [-0.1, 0.1, 0]]
      - [[-0.1, 0.1, 0], [-0.1, -0.1, 0]]
sensors:
  - name: l
    plugin: camera_lines
    camera: camera
    params: {target: edges, depth: current}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
