cmake_minimum_required(VERSION 3.22)
project(servosim VERSION 0.1.0 DESCRIPTION "Headless simulator for visual and multi-sensor servoing"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SERVOSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SERVOSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SERVOSIM_BUILD_BENCHMARKS "Build the Google Benchmark targets (never run as tests)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ServosimTargets)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(plugins/sdk)
add_subdirectory(engine)
add_subdirectory(sensors)
add_subdirectory(plugins/controllers)
include(ServosimInstall)  # install rules + servosim package config (cmake/ServosimInstall.cmake)

if(SERVOSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
