# engine/host/loader: finds, checks and loads plugin libraries (C++17 + dl).
# Depends on the SDK headers (the ABI and its text forms) and on
# servosim_scene only for PluginParam / SourceMark; never on other host code.
include(ServosimPlugin)  # SERVOSIM_PLUGIN_INSTALL_DIR

add_library(servosim_loader
  src/param_validation.cpp
  src/plugin_instance.cpp
  src/plugin_list.cpp
  src/plugin_registry.cpp
  src/probe.cpp
  src/shared_library.cpp
)
add_library(servosim::loader ALIAS servosim_loader)
target_include_directories(servosim_loader PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(servosim_loader PUBLIC servosim_sdk servosim_scene PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(servosim_loader PRIVATE
  SERVOSIM_BUILD_DIR="${CMAKE_BINARY_DIR}"
  SERVOSIM_BUILD_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
  SERVOSIM_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${SERVOSIM_PLUGIN_INSTALL_DIR}")
target_compile_features(servosim_loader PUBLIC cxx_std_17)
servosim_defaults(servosim_loader)
servosim_restrict_links(servosim_loader ALLOWED servosim_sdk servosim_scene ${CMAKE_DL_LIBS} "$<LINK_ONLY:${CMAKE_DL_LIBS}>")
