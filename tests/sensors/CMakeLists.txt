# tests/sensors: each sensor plugin loaded through its C ABI (dlopen of the
# built .so) and driven by a fake host (sensor_plugin_harness.hpp).
# servosim_sensor_test(<plugin>): tests/sensors/<plugin>_test.cpp, given the
# library's path as SERVOSIM_TEST_PLUGIN.
function(servosim_sensor_test plugin)
  set(name sensors_${plugin}_test)
  servosim_add_test(${name} ${plugin}_test.cpp LIBS servosim_testkit servosim_vs)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE SERVOSIM_TEST_PLUGIN="$<TARGET_FILE:${plugin}>")
  add_dependencies(${name} ${plugin})
endfunction()

servosim_sensor_test(pose3d)
servosim_sensor_test(hybrid_2half_d)
servosim_sensor_test(camera_lines)
servosim_sensor_test(camera_moments)
servosim_sensor_test(camera_sphere)
servosim_sensor_test(camera_points)
