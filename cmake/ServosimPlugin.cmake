# servosim_add_plugin(): builds a servosim plugin, in this tree or out of it
# (after find_package(servosim), which includes this file).
#
#   servosim_add_plugin(<target> SOURCES <file>...
#                       [LIBS <lib>...]             more libraries to link (privately)
#                       [OUTPUT_NAME <name>]        file name stem, default <target>
#                       [OUTPUT_DIRECTORY <dir>]    default ${CMAKE_BINARY_DIR}/plugins
#                       [NO_INSTALL])
#
# Makes a MODULE library <name>.so (no "lib" prefix: the file is named after
# the plugin, e.g. camera_points.so) linking servosim::sdk and servosim::vs.
# All plugins of a build land in one directory, ${CMAKE_BINARY_DIR}/plugins,
# which the host searches when it runs from that build tree; they install
# into <prefix>/lib/servosim/plugins, which an installed host searches (a
# plugin installed under another prefix is found through SERVOSIM_PLUGIN_PATH).
# Compiled with hidden visibility and linked with a version script: the entry
# point servosim_plugin_entry is the library's only exported symbol, so the
# static servosim libraries inside two plugins never clash.

# The install directory of plugins, relative to the prefix (the loader's
# SERVOSIM_INSTALL_PLUGIN_DIR is <prefix>/${SERVOSIM_PLUGIN_INSTALL_DIR}).
set(SERVOSIM_PLUGIN_INSTALL_DIR "lib/servosim/plugins")

function(servosim_add_plugin target)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_NAME;OUTPUT_DIRECTORY" "SOURCES;LIBS" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "servosim_add_plugin(${target}): unknown arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "servosim_add_plugin(${target}): SOURCES is required")
  endif()
  if(NOT ARG_OUTPUT_NAME)
    set(ARG_OUTPUT_NAME ${target})
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    set(ARG_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/plugins")
  endif()

  # Read here, not from the including scope: callers live in other directories.
  set(map "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/servosim_plugin.map")
  set(install_dir "lib/servosim/plugins")

  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE servosim::sdk servosim::vs ${ARG_LIBS})
  target_compile_features(${target} PRIVATE cxx_std_17)
  # A generator expression keeps multi-config generators from adding a <Config>/ subfolder.
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${ARG_OUTPUT_NAME}
    LIBRARY_OUTPUT_DIRECTORY "$<1:${ARG_OUTPUT_DIRECTORY}>"
    C_VISIBILITY_PRESET hidden
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(NOT APPLE AND NOT WIN32)
    target_link_options(${target} PRIVATE "LINKER:--version-script=${map}")
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS "${map}")
    # Unresolved symbols fail the link, not the host's dlopen (sanitizer
    # runtimes are resolved at load time, so not with them).
    if(NOT SERVOSIM_SANITIZE)
      target_link_options(${target} PRIVATE "LINKER:--no-undefined")
    endif()
  endif()
  if(TARGET servosim_sdk AND DEFINED SERVOSIM_WARNINGS)  # in this tree: the project's warnings
    target_compile_options(${target} PRIVATE "$<$<COMPILE_LANGUAGE:CXX>:${SERVOSIM_WARNINGS}>"
                                             "$<$<COMPILE_LANGUAGE:C>:-Wall;-Wextra;-Wpedantic>")
  endif()
  if(NOT ARG_NO_INSTALL)
    install(TARGETS ${target} LIBRARY DESTINATION ${install_dir} COMPONENT plugins)
  endif()
endfunction()
