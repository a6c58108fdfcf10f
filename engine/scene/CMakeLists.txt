# Scene files (docs/scene-format.md) -> the immutable servosim::scene::Scene.
find_package(yaml-cpp 0.7 REQUIRED)

add_library(servosim_scene
  src/echo.cpp
  src/field_reader.cpp
  src/pose_spec.cpp
  src/scene.cpp
  src/scene_error.cpp
  src/scene_file.cpp
  src/scene_loader.cpp
  src/sweep_loader.cpp
  src/yaml_tree.cpp
)
add_library(servosim::scene ALIAS servosim_scene)
target_include_directories(servosim_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(servosim_scene PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# yaml-cpp stays private: no yaml-cpp type appears in the public headers.
target_link_libraries(servosim_scene PUBLIC servosim_math PRIVATE yaml-cpp)
servosim_defaults(servosim_scene)
servosim_restrict_links(servosim_scene ALLOWED servosim_math yaml-cpp "$<LINK_ONLY:yaml-cpp>")
