# IBVS on the decoupled moment features of Tahri & Chaumette ("Point-based
# and region-based image moments for visual servoing of planar objects",
# IEEE T-RO 2005), for the pentagon of moments_ibvs.yaml:
# s = (xn, yn, an, alpha, qx, qy), L at the true plane of the target,
# C = L+ at the current s [6.82]-[6.83]; same initial and desired poses as the
# 4-point scenes of common/square_world.yaml.
#
# The features (camera_moments). an = Z* sqrt(a*/a), xn = an xg, yn = an yg,
# with a the area, a* its desired value and Z* the depth of the target plane
# along the ray through the desired image's centroid; here the desired view
# is parallel to the target at 0.75 m, so Z* = an* = 0.75 m and
# (xn*, yn*, an*) is the 3-D point of the target's centroid in c*. For a
# target parallel to the image, xn, yn, an are that point in the current
# camera frame and their L has the translation block -I3; alpha [6.39]-[6.40]
# does not move with translations [6.40]; qx, qy (Re and Im of
# q = c30 conj(c21)^3 / |c21|^4, complex centred moments of order 3) do not
# change under the image's translations, rotation and scaling, so they move
# with wx, wy only. The pentagon has no symmetry (q needs c21 != 0).
#
# Why C = L+ (current) and not the mean of moments_ibvs.yaml: the initial
# pose is turned 50 deg about the optical axis, and the (wx, wy) columns of
# L of alpha and of qx, qy turn with the image, so L and L* differ by that
# turn and their mean is a poor model (measured with this scene: the mean
# converges in 895 iterations with the camera travelling 5.6 times the
# distance between its initial and desired positions; C = L+ in 812
# iterations, 1.2 times). With an exact, square L, every error decays as
# exp(-lambda t): (xn, yn, an) and the image centroid (xn/an, yn/an) move on
# straight lines, and the target's centroid on a nearly straight line in the
# camera frame. The camera's own path is not straight: it turns by 52 deg
# while it translates (tests/host/moments_normalized_test.cpp measures all
# of this).
include: common/square_world.yaml
name: moments_normalized
targets:
  - name: pentagon
    body: target
    polygon: [[-0.12, -0.08, 0], [0.1, -0.1, 0], [0.14, 0.09, 0], [-0.06, 0.11, 0], [-0.14, 0.03, 0]]
sensors:
  - name: m
    plugin: camera_moments
    camera: camera
    params: {target: pentagon, depth: current, features: [xn, yn, an, alpha, qx, qy]}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
