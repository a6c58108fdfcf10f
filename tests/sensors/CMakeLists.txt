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
servosim_sensor_test(proximity)

# The proximity scenes run whole (scenes/proximity_planar_rest.yaml and
# tests/host/scenes/proximity_noisy.yaml), linking what tests/host links.
servosim_add_test(sensors_proximity_scene_test proximity_scene_test.cpp
                  LIBS servosim_host servosim_scene servosim_world servosim_vs servosim_math)
target_compile_definitions(sensors_proximity_scene_test PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SERVOSIM_TEST_SCENES="${PROJECT_SOURCE_DIR}/tests/host/scenes"
                           SERVOSIM_CLI="$<TARGET_FILE:servosim>")
add_dependencies(sensors_proximity_scene_test proximity regulator servosim)
servosim_add_test(vision_test vision_test.cpp LIBS servosim_vision servosim_render servosim_vs servosim_math)
