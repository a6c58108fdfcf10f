# Sensor plugins, one folder each; each is a shared library loaded at run time.
add_library(servosim_sensors_common INTERFACE)
target_include_directories(servosim_sensors_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common
                           # servosim/render/distortion.hpp (header-only): the lens model the renderer draws with
                           ${PROJECT_SOURCE_DIR}/engine/render/include)

file(GLOB sensor_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS sensor_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
