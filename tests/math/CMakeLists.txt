servosim_add_test(math_test se3_test.cpp theta_u_test.cpp twist_transform_test.cpp linalg_test.cpp plane_test.cpp)
