# plugins/sdk: C ABI header + C++ SDK (header-only) + servosim_add_plugin()
add_library(servosim_sdk INTERFACE)
add_library(servosim::sdk ALIAS servosim_sdk)
target_include_directories(servosim_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# The SDK speaks servosim's math types (Pose, Vector3); it is headers only.
target_link_libraries(servosim_sdk INTERFACE servosim_math)
target_compile_features(servosim_sdk INTERFACE cxx_std_17)
servosim_restrict_links(servosim_sdk ALLOWED servosim_math)

# servosim_add_plugin() for sensors/ and plugins/controllers/ (CMake functions are global).
include(ServosimPlugin)

# The plugin author's test kit (servosim/testkit.hpp): a fake host, loading a
# built plugin, finite-difference checks of its interaction matrices.
add_library(servosim_testkit INTERFACE)
add_library(servosim::testkit ALIAS servosim_testkit)
target_link_libraries(servosim_testkit INTERFACE servosim_sdk ${CMAKE_DL_LIBS})
