# tests/host: whole runs through the Simulation (scene file -> plugins -> loop),
# with the plugins built in this tree, and the servosim command itself.
set(HOST_FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
foreach(fixture faulty_sensor faulty_controller wrong_jacobian rank_deficient_sensor)
  servosim_add_plugin(host_fixture_${fixture} SOURCES fixtures/${fixture}.cpp OUTPUT_NAME ${fixture}
                      OUTPUT_DIRECTORY ${HOST_FIXTURE_DIR} NO_INSTALL)
endforeach()
# A controller of ABI revision 2.1, in plain C: twists only.
servosim_add_plugin(host_fixture_twist_controller_2_1 SOURCES fixtures/twist_controller_2_1.c
                    OUTPUT_NAME twist_controller_2_1 OUTPUT_DIRECTORY ${HOST_FIXTURE_DIR} NO_INSTALL)

set(host_defines SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SERVOSIM_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/scenes"
                 SERVOSIM_TEST_FIXTURE_DIR="${HOST_FIXTURE_DIR}" SERVOSIM_CLI="$<TARGET_FILE:servosim>")

# servosim_host_test(<name> <plugins the runs load>...)
function(servosim_host_test name)
  servosim_add_test(host_${name} ${name}.cpp LIBS servosim_host servosim_scene servosim_world servosim_vs servosim_math)
  target_compile_definitions(host_${name} PRIVATE ${host_defines})
  add_dependencies(host_${name} ${ARGN})
endfunction()

servosim_host_test(closed_loop_test camera_points camera_lines camera_moments camera_sphere pose3d regulator tracking hybrid)
servosim_host_test(plugin_faults_test camera_points regulator host_fixture_faulty_sensor host_fixture_faulty_controller)
servosim_host_test(cli_test servosim camera_points pose3d regulator)
servosim_host_test(setup_test camera_points regulator)
servosim_host_test(jacobian_check_test servosim camera_points camera_lines camera_moments camera_sphere pose3d proximity
                   regulator tracking hybrid host_fixture_wrong_jacobian)
servosim_host_test(seams_test camera_points camera_sphere regulator hybrid host_fixture_faulty_sensor
                   host_fixture_rank_deficient_sensor)
servosim_host_test(host_stages_test camera_points regulator host_fixture_faulty_sensor)
servosim_host_test(outputs_test servosim camera_points tracking regulator host_fixture_faulty_controller)
servosim_host_test(moments_normalized_test camera_moments regulator)
servosim_host_test(rendered_features_test camera_lines camera_moments camera_sphere regulator)

# Whole runs against ViSP itself (cmake/ViSPReference.cmake): the same task in
# vpServo + vpSimulatorCamera and in servosim, iteration by iteration.
if(SERVOSIM_HAVE_VISP)
  servosim_host_test(visp_parity_test camera_points regulator)
  target_link_libraries(host_visp_parity_test PRIVATE servosim_visp_reference)
endif()

# The arm carrying the camera (eye-in-hand, kinematic actuation).
servosim_host_test(arm_test servosim camera_points regulator)
target_link_libraries(host_arm_test PRIVATE servosim_robot)

# The task Jacobian of every sensor placement against finite differences.
servosim_host_test(task_jacobian_test camera_points proximity regulator)
target_link_libraries(host_task_jacobian_test PRIVATE servosim_robot)

# The other arm scenes, and the controllers on an arm (joint space, ABI 2.1 twists).
servosim_host_test(arm_scenes_test camera_points proximity regulator host_fixture_twist_controller_2_1)
target_link_libraries(host_arm_scenes_test PRIVATE servosim_robot)

# servosim analyze: the task at a configuration, its virtual link and stability products.
find_package(nlohmann_json 3.10 REQUIRED)
servosim_host_test(analysis_test servosim camera_points camera_sphere proximity regulator)
target_link_libraries(host_analysis_test PRIVATE nlohmann_json::nlohmann_json)

# servosim preview: the cameras rendered headless (engine/render), read back with OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
servosim_host_test(preview_test servosim)
target_link_libraries(host_preview_test PRIVATE servosim_render opencv_core opencv_imgcodecs)
target_include_directories(host_preview_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The closed loop through pixels: the sensors' rendered mode in whole runs.
servosim_host_test(rendered_scenes_test camera_points pose3d regulator)

# Sweeps: samples, workers, shards and merge, the sweep file's errors.
servosim_host_test(sweep_test servosim camera_points pose3d regulator)
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(host_sweep_test PRIVATE SERVOSIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
