# IBVS on the image moments of a planar pentagon [6.33]-[6.40]:
# s = (a, xg, yg, alpha, mu30, mu21), L at the true plane of the target,
# C = (1/2 L + 1/2 L*)+ [6.86]; same initial and desired poses as the
# 4-point scenes of common/square_world.yaml.
#
# Why these six. a, xg, yg, alpha [6.34], [6.40] control vz, (vx, wy),
# (vy, wx) and wz; two more features must tell vx from wy and vy from wx.
# Seen face-on (A = B = 0 [6.25], the desired pose), a centred moment mu_ij
# does not move with vx, vy ([6.38]: its vx, vy terms are multiples of A, B)
# but moves with wx, wy: centred moments complete the set. Those of order 2
# (mu20, mu11, mu02) move with wx, wy only through the third-order moments,
# so with this shape they give a poorly conditioned set (normalised
# condition number at the desired pose ~1e3 to 3e4); the third-order pair
# (mu30, mu21) gives ~10 at the desired pose and ~30 at the initial one
# (rows scaled to unit norm, as the logged condition number is; the raw
# matrix is ~4e5 and ~6e6 because mu_3j are ~1e-5 while alpha is ~1, which is
# why the project's singularity test scales the rows). The pentagon has no
# symmetry: a shape with a centre of symmetry has mu_3j = 0, and a square seen
# face-on has no alpha at all. The better-decoupled choice built from
# normalised moments and moment invariants (Tahri & Chaumette) is
# scenes/moments_normalized.yaml.
include: common/square_world.yaml
name: moments_ibvs
targets:
  - name: pentagon
    body: target
    polygon: [[-0.12, -0.08, 0], [0.1, -0.1, 0], [0.14, 0.09, 0], [-0.06, 0.11, 0], [-0.14, 0.03, 0]]
sensors:
  - name: m
    plugin: camera_moments
    camera: camera
    params: {target: pentagon, depth: current, features: [a, xg, yg, alpha], moments: [mu30, mu21]}
controller:
  plugin: regulator
  params: {combination: mean}
  gain: 0.5
