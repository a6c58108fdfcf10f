# Install rules of the plugin SDK package: `cmake --install build --prefix P`
# (or `--component sdk` for the package alone) lays out
#
#   P/include/servosim/plugin_abi.h, sdk.hpp, sdk_params.hpp, abi_names.hpp,
#                      jacobian_check.hpp, testkit.hpp (servosim::testkit)
#   P/include/servosim/math/*.hpp, P/include/servosim/vs/*.hpp
#   P/lib/libservosim_math.a, P/lib/libservosim_vs.a          (static, PIC)
#   P/lib/cmake/servosim/servosimConfig.cmake, ...Version.cmake, servosimTargets*.cmake,
#                        ServosimPlugin.cmake, servosim_plugin.map
#   P/lib/servosim/plugins/*.so                               (component "plugins")
#
# so that an out-of-tree plugin builds with find_package(servosim) and
# servosim_add_plugin(). Included from the top-level CMakeLists.txt after the
# targets exist.
include(CMakePackageConfigHelpers)

set(_servosim_root "${CMAKE_CURRENT_LIST_DIR}/..")
set(_servosim_cmake_dir "lib/cmake/servosim")

set_target_properties(servosim_math PROPERTIES EXPORT_NAME math)
set_target_properties(servosim_vs PROPERTIES EXPORT_NAME vs)
set_target_properties(servosim_sdk PROPERTIES EXPORT_NAME sdk)
set_target_properties(servosim_testkit PROPERTIES EXPORT_NAME testkit)

# A sanitized build installs instrumented static libraries: whatever links them
# (an out-of-tree plugin) is compiled and linked with the same sanitizers, so it
# pulls in their runtime (as DT_NEEDED with GCC) and is checked too.
if(SERVOSIM_SANITIZE)
  target_compile_options(servosim_math INTERFACE "$<INSTALL_INTERFACE:${SERVOSIM_SANITIZE_COMPILE_OPTIONS}>")
  target_link_options(servosim_math INTERFACE "$<INSTALL_INTERFACE:${SERVOSIM_SANITIZE_LINK_OPTIONS}>")
endif()

install(TARGETS servosim_math servosim_vs servosim_sdk servosim_testkit
  EXPORT servosimTargets
  ARCHIVE DESTINATION lib COMPONENT sdk
  LIBRARY DESTINATION lib COMPONENT sdk
  INCLUDES DESTINATION include)

install(DIRECTORY
    "${_servosim_root}/plugins/sdk/include/"
    "${_servosim_root}/engine/math/include/"
    "${_servosim_root}/engine/vs/include/"
  DESTINATION include
  COMPONENT sdk
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")

install(EXPORT servosimTargets
  NAMESPACE servosim::
  DESTINATION ${_servosim_cmake_dir}
  COMPONENT sdk)

configure_package_config_file("${_servosim_root}/cmake/servosimConfig.cmake.in"
  "${PROJECT_BINARY_DIR}/servosimConfig.cmake"
  INSTALL_DESTINATION ${_servosim_cmake_dir})
# 0.x: a minor version may change the ABI.
write_basic_package_version_file("${PROJECT_BINARY_DIR}/servosimConfigVersion.cmake"
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)

install(FILES
    "${PROJECT_BINARY_DIR}/servosimConfig.cmake"
    "${PROJECT_BINARY_DIR}/servosimConfigVersion.cmake"
    "${_servosim_root}/cmake/ServosimPlugin.cmake"
    "${_servosim_root}/cmake/servosim_plugin.map"
  DESTINATION ${_servosim_cmake_dir}
  COMPONENT sdk)
