# square_ibvs_mean with the controller's model of the focal length twice the
# true one (model_intrinsics): L-hat is wrong by a factor of about 2, and the
# stability products of [6.66] and [6.81] drop from 1 (tests/host/analysis_test.cpp).
include: ../../../scenes/square_ibvs_mean.yaml
name: analysis_square_focal_error
cameras:
  - name: camera
    intrinsics: {fx: 800, fy: 800, cx: 320, cy: 240, width: 640, height: 480}
    model_intrinsics: {fx: 1600, fy: 1600, cx: 320, cy: 240, width: 640, height: 480}
    relative_to: target
    initial_cMo: {translation: [0.15, -0.1, 1.0], theta_u_deg: [10, -10, 50]}
    desired_cMo: {translation: [0, 0, 0.75]}
