find_package(GTest REQUIRED)
include(GoogleTest)

add_library(servosim_test_support INTERFACE)
target_include_directories(servosim_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(servosim_test_support INTERFACE servosim_math GTest::gtest GTest::gtest_main)

# The environment of every test in a sanitized build: any report or leak
# aborts the test. The suppressions name system libraries only (see the file).
set(SERVOSIM_TEST_ENVIRONMENT "")
if(SERVOSIM_SANITIZE)
  set(SERVOSIM_TEST_ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1"
      "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_suppressions.txt")
endif()

# servosim_add_test(<name> <sources>... [LIBS <libs>...]): one GoogleTest
# executable, each TEST registered with ctest.
function(servosim_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE servosim_test_support ${ARG_LIBS})
  servosim_defaults(${name})
  # Test code at -O1 in a Release build: its own work is small (the libraries
  # and plugins it drives keep -O3), and its Eigen-heavy files compile about
  # 30 % faster (camera_moments_test.cpp: 32 s at -O3, 23 s at -O1), which is
  # most of CI's time. GCC takes the last -O.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  if(SERVOSIM_TEST_ENVIRONMENT)
    # gtest_discover_tests(PROPERTIES) splits a list-valued ENVIRONMENT into
    # bad arguments: set it on the discovered tests (${name}_TESTS) instead,
    # in a file ctest includes after the discovery's.
    set(env_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_environment.cmake")
    file(WRITE "${env_file}" "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES ENVIRONMENT "
                             "[==[${SERVOSIM_TEST_ENVIRONMENT}]==])\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${env_file}")
  endif()
endfunction()

include(${PROJECT_SOURCE_DIR}/cmake/ViSPReference.cmake)

add_subdirectory(math)
add_subdirectory(vs)
add_subdirectory(scene)
add_subdirectory(robot)
add_subdirectory(output)
add_subdirectory(host)
add_subdirectory(plugins)
add_subdirectory(sensors)
add_subdirectory(world)
add_subdirectory(render)
add_subdirectory(fuzz)

if(SERVOSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
