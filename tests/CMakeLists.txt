find_package(GTest REQUIRED)
include(GoogleTest)

add_library(servosim_test_support INTERFACE)
target_include_directories(servosim_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(servosim_test_support INTERFACE servosim_math GTest::gtest GTest::gtest_main)

# servosim_add_test(<name> <sources>... [LIBS <libs>...]): one GoogleTest
# executable, each TEST registered with ctest.
function(servosim_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE servosim_test_support ${ARG_LIBS})
  servosim_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(math)
add_subdirectory(vs)
add_subdirectory(scene)
add_subdirectory(output)
add_subdirectory(host)
add_subdirectory(plugins)
add_subdirectory(sensors)
add_subdirectory(world)

if(SERVOSIM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
