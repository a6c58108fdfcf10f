# The plugin loader is its own library (dl only), used by the run loop and the CLI.
add_subdirectory(loader)

add_library(servosim_host
  src/analysis.cpp
  src/diagnostics.cpp
  src/camera_images.cpp
  src/host_services.cpp
  src/jacobian_check.cpp
  src/model.cpp
  src/plant.cpp
  src/scene_view.cpp
  src/sensor_stack.cpp
  src/simulation.cpp
  src/stop_rules.cpp
  src/sweep.cpp
)
add_library(servosim::host ALIAS servosim_host)
target_include_directories(servosim_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(servosim_host PUBLIC servosim_scene servosim_output servosim_loader servosim::sdk servosim_math
                      servosim_render PRIVATE servosim_world)
servosim_defaults(servosim_host)
# servosim analyze (src/analysis.cpp): the virtual links and stability products of engine/vs, written as JSON.
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(servosim_host PUBLIC servosim_vs PRIVATE nlohmann_json::nlohmann_json)
