# tests/plugins: the SDK, the loader and the installed package.
#
# Fixture plugins are built by servosim_add_plugin() itself, each into its
# own directory under ${FIXTURE_DIR} (never into the real plugin directory).
set(FIXTURE_DIR ${CMAKE_CURRENT_BINARY_DIR}/fixtures)
set(SERVOSIM_PLUGIN_FIXTURES "")

# servosim_fixture(<name> SOURCES ... [DIR <subdir>] [DEFINES ...]): <FIXTURE_DIR>/<subdir or name>/<name>.so
function(servosim_fixture name)
  cmake_parse_arguments(ARG "" "DIR" "SOURCES;DEFINES" ${ARGN})
  if(NOT ARG_DIR)
    set(ARG_DIR ${name})
  endif()
  servosim_add_plugin(fixture_${name} SOURCES ${ARG_SOURCES} OUTPUT_NAME ${name}
                      OUTPUT_DIRECTORY ${FIXTURE_DIR}/${ARG_DIR} NO_INSTALL)
  target_include_directories(fixture_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(ARG_DEFINES)
    target_compile_definitions(fixture_${name} PRIVATE ${ARG_DEFINES})
  endif()
  set(SERVOSIM_PLUGIN_FIXTURES ${SERVOSIM_PLUGIN_FIXTURES} fixture_${name} PARENT_SCOPE)
endfunction()

servosim_fixture(good_sensor SOURCES fixtures/good_sensor.cpp)
servosim_fixture(good_controller SOURCES fixtures/good_controller.cpp)
servosim_fixture(throwing_sensor SOURCES fixtures/throwing_sensor.cpp)
servosim_fixture(failing_create SOURCES fixtures/failing_create.cpp)
servosim_fixture(declared_rows SOURCES fixtures/declared_rows.cpp)
servosim_fixture(duplicate_a DIR duplicate SOURCES fixtures/duplicate.cpp DEFINES FIXTURE_VARIANT="a")
servosim_fixture(duplicate_b DIR duplicate SOURCES fixtures/duplicate.cpp DEFINES FIXTURE_VARIANT="b")
# Plain C plugins, one defect each (see fixtures/raw_plugin.c).
set(raw_defects c_sensor bad_abi_version bad_struct_size null_descriptor missing_measure unknown_kind bad_name
    bad_default missing_destroy newer_descriptor newer_sensor_table choice_without_choices)
set(defect 0)
foreach(name IN LISTS raw_defects)
  servosim_fixture(${name} SOURCES fixtures/raw_plugin.c DEFINES FIXTURE_DEFECT=${defect} FIXTURE_NAME="${name}")
  math(EXPR defect "${defect} + 1")
endforeach()
# Not a plugin at all: plain MODULE library, no entry point.
add_library(fixture_no_entry_point MODULE fixtures/no_entry_point.c)
set_target_properties(fixture_no_entry_point PROPERTIES PREFIX "" OUTPUT_NAME no_entry_point
                      LIBRARY_OUTPUT_DIRECTORY "$<1:${FIXTURE_DIR}/no_entry_point>")
list(APPEND SERVOSIM_PLUGIN_FIXTURES fixture_no_entry_point)
# Not plugins either: one marks that it was loaded, one aborts when loaded.
foreach(lib marker_library crashing_library)
  add_library(fixture_${lib} MODULE fixtures/${lib}.c)
  set_target_properties(fixture_${lib} PROPERTIES PREFIX "" OUTPUT_NAME ${lib}
                        LIBRARY_OUTPUT_DIRECTORY "$<1:${FIXTURE_DIR}/${lib}>")
  list(APPEND SERVOSIM_PLUGIN_FIXTURES fixture_${lib})
endforeach()

set(test_defines SERVOSIM_TEST_FIXTURE_DIR="${FIXTURE_DIR}"
                 SERVOSIM_TEST_BUILD_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
                 SERVOSIM_TEST_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/lib/servosim/plugins")

# servosim_plugin_test(<name> [loader]): tests/plugins/<name>.cpp
function(servosim_plugin_test name)
  servosim_add_test(plugins_${name} ${name}.cpp LIBS servosim_testkit ${ARGN})
  target_include_directories(plugins_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(plugins_${name} PRIVATE ${test_defines})
  add_dependencies(plugins_${name} ${SERVOSIM_PLUGIN_FIXTURES})
endfunction()

servosim_plugin_test(sdk_params_test)
servosim_plugin_test(sdk_test)
servosim_plugin_test(shared_library_test servosim_loader)
servosim_plugin_test(plugin_registry_test servosim_loader)
servosim_plugin_test(param_validation_test servosim_loader)
servosim_plugin_test(plugin_instance_test servosim_loader)
servosim_plugin_test(plugin_list_test servosim_loader)
add_dependencies(plugins_plugin_list_test regulator hybrid)
servosim_plugin_test(controller_gain_test)
add_dependencies(plugins_controller_gain_test regulator tracking hybrid)
servosim_plugin_test(joint_space_controllers_test)
add_dependencies(plugins_joint_space_controllers_test regulator tracking hybrid)
# Through the host's registry and resolver: scene file -> search path -> errors with marks.
servosim_plugin_test(scene_plugins_test servosim_loader servosim_host servosim_scene)
target_compile_definitions(plugins_scene_plugins_test PRIVATE SERVOSIM_CLI="$<TARGET_FILE:servosim>")
add_dependencies(plugins_scene_plugins_test servosim)

# Loads plugin libraries through the registry and measures with a fake host:
# the out-of-tree test's check (servosim_plugin_check --help).
add_executable(servosim_plugin_check plugin_check_main.cpp)
target_include_directories(servosim_plugin_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(servosim_plugin_check PRIVATE servosim_loader servosim_testkit)
servosim_defaults(servosim_plugin_check)

# Only the entry point is exported from a plugin built by servosim_add_plugin().
add_test(NAME plugins_exports_only_entry_point
         COMMAND ${CMAKE_COMMAND} -DLIBRARY=$<TARGET_FILE:fixture_good_sensor> -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/exports_test.cmake)

# Install into a temporary prefix, build plugins/examples/example_centroid
# against it with find_package(servosim), with its own GoogleTest on the test
# kit (servosim::testkit), run that test, load the plugin, then run its scene
# with `servosim run` (the plugin found through SERVOSIM_PLUGIN_PATH, the
# controller in this build's plugin directory). Needs the servosim program
# and the controller plugins built (the whole build before ctest).
set(out_of_tree_args)
if(TARGET servosim)
  list(APPEND out_of_tree_args -DSERVOSIM_EXE=$<TARGET_FILE:servosim>
                               -DSCENE=${PROJECT_SOURCE_DIR}/plugins/examples/example_centroid/scene.yaml
                               -DPLUGIN_DIR=${CMAKE_BINARY_DIR}/plugins)
endif()
add_test(NAME plugins_out_of_tree
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/plugins/examples/example_centroid
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree
                 -DCHECK=$<TARGET_FILE:servosim_plugin_check>
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 ${out_of_tree_args}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.cmake)
set_tests_properties(plugins_out_of_tree PROPERTIES TIMEOUT 600 LABELS "slow;install")
if(SERVOSIM_TEST_ENVIRONMENT)
  set_tests_properties(plugins_exports_only_entry_point plugins_out_of_tree
                       PROPERTIES ENVIRONMENT "${SERVOSIM_TEST_ENVIRONMENT}")
endif()
