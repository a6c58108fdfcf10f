# IBVS on a sphere: s = (a, xg, yg), the area and centre of gravity of its
# image ellipse, with L [6.34] on the limb plane, which is [6.88] for a
# centred sphere and holds for any sphere position. L has rank 3: the three
# rotations about the sphere's centre leave s unchanged [6.89] (a pivot-ball
# link). C = L+ at the current features [6.82]-[6.83] controls the 3
# constrained dof and leaves the 3 others free (the least-norm twist has no
# component along them), so the camera reaches a pose with s = s*, not the
# desired pose itself. The `hybrid` controller can use those free dof for a
# secondary task [6.92]-[6.97].
include: common/square_world.yaml
name: sphere_ibvs
world:
  bodies:
    - name: ball
      pose: {translation: [0, 0, 0]}
      shape: {type: sphere, radius: 0.05}
targets:
  - name: ball
    body: ball
    sphere: {center: [0, 0, 0], radius: 0.05}
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: ball
    initial_cMo: {translation: [0.08, -0.06, 0.8], theta_u_deg: [10, -10, 30]}
    desired_cMo: {translation: [0, 0, 0.5]}
sensors:
  - name: b
    plugin: camera_sphere
    camera: camera
    params: {target: ball, depth: current}
controller:
  plugin: regulator
  params: {combination: current}
  gain: 0.5
