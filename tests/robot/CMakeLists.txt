# tests/robot: URDF loading (errors in our words, at their line) and the
# kinematics of the shipped arms against finite differences.
servosim_add_test(robot_test kinematics_test.cpp urdf_test.cpp LIBS servosim_robot servosim_math)
target_compile_definitions(robot_test PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
