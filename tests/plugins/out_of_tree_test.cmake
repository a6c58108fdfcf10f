# The installed package works for an out-of-tree plugin:
#   1. cmake --install BUILD_DIR --prefix WORK_DIR/prefix --component sdk
#   2. configure + build EXAMPLE_DIR against that prefix (find_package(servosim)),
#      with the example's own GoogleTest (-DEXAMPLE_CENTROID_TESTS=ON: GTest
#      and the installed servosim::testkit; in a sanitized build the kit's
#      flags come with servosim::math, so the test is instrumented too)
#   3. runs that test (ctest in the example's build): the kit loads the built
#      plugin, checks s, L_true and L_hat against finite differences
#   4. the built plugin exports only its entry point and loads through the
#      registry (CHECK: servosim_plugin_check), and installs into
#      <prefix>/lib/servosim/plugins
#   5. when SERVOSIM_EXE and SCENE are given: runs
#        SERVOSIM_PLUGIN_PATH=<example build>/plugins \
#        servosim run SCENE --out WORK_DIR/run [--plugin-path PLUGIN_DIR] --quiet --no-plots
#      (PLUGIN_DIR: the build tree's own plugins, e.g. the controller) and
#      checks that the run converged (exit code 0, summary.json says so) and
#      that log.csv holds the out-of-tree sensor's features.
# Usage: cmake -DBUILD_DIR=.. -DEXAMPLE_DIR=.. -DWORK_DIR=.. -DCHECK=.. [-DGENERATOR=..]
#              [-DCXX_COMPILER=..] [-DBUILD_TYPE=..] [-DSERVOSIM_EXE=.. -DSCENE=.. [-DPLUGIN_DIR=..]]
#              -P out_of_tree_test.cmake
cmake_minimum_required(VERSION 3.22)

foreach(var BUILD_DIR EXAMPLE_DIR WORK_DIR CHECK)
  if(NOT ${var})
    message(FATAL_ERROR "out_of_tree_test: -D${var}=... is required")
  endif()
endforeach()
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "out_of_tree_test: ${step} failed (${rc})\ncommand: ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
  message(STATUS "out_of_tree_test: ${step}: ok")
endfunction()

set(prefix ${WORK_DIR}/prefix)
set(example_build ${WORK_DIR}/example-build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

run("install the sdk component" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component sdk)
foreach(f include/servosim/plugin_abi.h include/servosim/sdk.hpp include/servosim/math/types.hpp
          include/servosim/vs/feature.hpp lib/cmake/servosim/servosimConfig.cmake
          lib/cmake/servosim/servosimConfigVersion.cmake lib/cmake/servosim/ServosimPlugin.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "out_of_tree_test: the install lacks ${f}")
  endif()
endforeach()

set(configure_args -S ${EXAMPLE_DIR} -B ${example_build} -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
    -DCMAKE_INSTALL_PREFIX=${prefix} -DEXAMPLE_CENTROID_TESTS=ON)
if(GENERATOR)
  list(APPEND configure_args -G ${GENERATOR})
endif()
if(CXX_COMPILER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
run("configure the example" ${CMAKE_COMMAND} ${configure_args})
run("build the example" ${CMAKE_COMMAND} --build ${example_build})

set(plugin ${example_build}/plugins/example_centroid.so)
if(NOT EXISTS ${plugin})
  message(FATAL_ERROR "out_of_tree_test: ${plugin} was not built")
endif()
# The plugin author's own test, with the installed test kit; no test
# registered is a failure. The environment (a sanitized build's ASAN_OPTIONS,
# ...) is this test's, passed on.
run("the example's own test (ctest)" ${CMAKE_CTEST_COMMAND} --test-dir ${example_build} -C ${BUILD_TYPE}
    --output-on-failure --no-tests=error)
message(STATUS "${last_output}")
run("exports" ${CMAKE_COMMAND} -DLIBRARY=${plugin} -P ${CMAKE_CURRENT_LIST_DIR}/exports_test.cmake)

# The registry loads it with no refusal; a fake host with a square target
# centred on the optical axis gives s = (0, 0) at the current pose.
run("load and measure" ${CHECK} --dir ${example_build}/plugins --expect example_centroid --param target=square
    --expect-s 0,0)
message(STATUS "${last_output}")

run("install the example" ${CMAKE_COMMAND} --install ${example_build})
if(NOT EXISTS ${prefix}/lib/servosim/plugins/example_centroid.so)
  message(FATAL_ERROR "out_of_tree_test: the example did not install into ${prefix}/lib/servosim/plugins")
endif()

if(SERVOSIM_EXE AND SCENE)
  set(run_dir ${WORK_DIR}/run)
  set(run_args run ${SCENE} --out ${run_dir} --quiet --no-plots)
  if(PLUGIN_DIR)
    list(APPEND run_args --plugin-path ${PLUGIN_DIR})
  endif()
  # Only the out-of-tree build provides example_centroid: the scene must find
  # it through SERVOSIM_PLUGIN_PATH.
  execute_process(COMMAND ${CMAKE_COMMAND} -E env SERVOSIM_PLUGIN_PATH=${example_build}/plugins
                          ${SERVOSIM_EXE} ${run_args}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(context "command: SERVOSIM_PLUGIN_PATH=${example_build}/plugins ${SERVOSIM_EXE} ${run_args}\n${out}\n${err}")
  if(NOT EXISTS ${run_dir}/summary.json)
    message(FATAL_ERROR "out_of_tree_test: servosim run (exit ${rc}) wrote no ${run_dir}/summary.json\n${context}")
  endif()
  file(READ ${run_dir}/summary.json summary)
  # The example's scene is built to converge: exit code 0 and a verdict to match.
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "out_of_tree_test: servosim run exited ${rc}, expected 0 (converged)\n${summary}\n${context}")
  endif()
  string(JSON converged ERROR_VARIABLE json_error GET "${summary}" converged)
  if(json_error OR NOT converged STREQUAL "ON")
    message(FATAL_ERROR "out_of_tree_test: summary.json does not say converged: true (${json_error})\n${summary}")
  endif()
  string(JSON sensor ERROR_VARIABLE json_error GET "${summary}" plugins sensors 0)
  if(json_error OR NOT sensor STREQUAL "example_centroid")
    message(FATAL_ERROR "out_of_tree_test: summary.json plugins.sensors[0] is not example_centroid (${json_error})\n${summary}")
  endif()
  if(NOT EXISTS ${run_dir}/log.csv)
    message(FATAL_ERROR "out_of_tree_test: the run wrote no ${run_dir}/log.csv")
  endif()
  file(STRINGS ${run_dir}/log.csv header LIMIT_COUNT 1)
  if(NOT header MATCHES "(^|,)s_centroid_xg(,|$)" OR NOT header MATCHES "(^|,)s_centroid_yg(,|$)")
    message(FATAL_ERROR "out_of_tree_test: log.csv has no s_centroid_xg, s_centroid_yg columns of the out-of-tree "
                        "sensor 'centroid'\nheader: ${header}")
  endif()
  message(STATUS "out_of_tree_test: servosim run: converged, sensor ${sensor}, summary.json and log.csv written")
endif()
message(STATUS "out_of_tree_test: passed")
