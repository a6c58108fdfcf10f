# Project-wide compile settings and the dependency-direction check.

set(SERVOSIM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)

# Sanitizers reach every target of the tree (directory-wide options); the
# installed servosim::math passes them on to out-of-tree plugins
# (ServosimInstall.cmake). -fno-sanitize-recover: a UBSan report aborts, so the
# test fails, instead of printing and going on.
if(SERVOSIM_SANITIZE)
  set(SERVOSIM_SANITIZE_COMPILE_OPTIONS -fsanitize=address,undefined -fno-omit-frame-pointer
                                        -fno-sanitize-recover=undefined)
  set(SERVOSIM_SANITIZE_LINK_OPTIONS -fsanitize=address,undefined)
  add_compile_options(${SERVOSIM_SANITIZE_COMPILE_OPTIONS})
  add_link_options(${SERVOSIM_SANITIZE_LINK_OPTIONS})
endif()

# servosim_defaults(<target>): warnings for a target of ours.
function(servosim_defaults target)
  target_compile_options(${target} PRIVATE ${SERVOSIM_WARNINGS})
endfunction()

# servosim_restrict_links(<target> ALLOWED <lib>...): fails the configure step
# if <target> links anything outside ALLOWED. Keeps engine/math and engine/vs
# on Eigen alone, as docs/design.md requires.
function(servosim_restrict_links target)
  cmake_parse_arguments(ARG "" "" "ALLOWED" ${ARGN})
  foreach(prop LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
    get_target_property(libs ${target} ${prop})
    if(NOT libs)
      continue()
    endif()
    foreach(lib IN LISTS libs)
      if(NOT lib IN_LIST ARG_ALLOWED)
        message(FATAL_ERROR "${target} may link only ${ARG_ALLOWED}, but links ${lib} (${prop})")
      endif()
    endforeach()
  endforeach()
endfunction()
