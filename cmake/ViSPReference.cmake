# ViSP, the reference library of visual servoing, as the tests and benchmarks
# compare with it (Debian: libvisp-vs-dev, libvisp-robot-dev; installed by
# cmake/setup-debian.sh). Debian's ViSP 3.5 packages ship no CMake config, so
# the headers and libraries are found directly. Defines the target
# servosim_visp_reference and SERVOSIM_HAVE_VISP; servosim itself never
# links ViSP.
find_path(SERVOSIM_VISP_INCLUDE_DIR visp3/vs/vpServo.h PATH_SUFFIXES ${CMAKE_LIBRARY_ARCHITECTURE})
find_path(SERVOSIM_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
set(_visp_libraries "")
set(SERVOSIM_HAVE_VISP ON)
foreach(module vs robot visual_features core)
  find_library(SERVOSIM_VISP_${module}_LIBRARY visp_${module})
  if(SERVOSIM_VISP_${module}_LIBRARY)
    list(APPEND _visp_libraries ${SERVOSIM_VISP_${module}_LIBRARY})
  else()
    set(SERVOSIM_HAVE_VISP OFF)
  endif()
endforeach()
if(NOT SERVOSIM_VISP_INCLUDE_DIR OR NOT SERVOSIM_OPENCV_INCLUDE_DIR)
  set(SERVOSIM_HAVE_VISP OFF)
endif()

if(SERVOSIM_HAVE_VISP AND NOT TARGET servosim_visp_reference)
  add_library(servosim_visp_reference INTERFACE)
  # ViSP's headers include OpenCV's and Eigen's; as system headers, their
  # warnings are not ours.
  target_include_directories(servosim_visp_reference SYSTEM INTERFACE ${SERVOSIM_VISP_INCLUDE_DIR}
                                                                       ${SERVOSIM_OPENCV_INCLUDE_DIR})
  target_link_libraries(servosim_visp_reference INTERFACE ${_visp_libraries})
  message(STATUS "servosim: ViSP found (${SERVOSIM_VISP_vs_LIBRARY}): the ViSP parity tests are built")
elseif(NOT SERVOSIM_HAVE_VISP)
  message(STATUS "servosim: ViSP not found (libvisp-vs-dev, libvisp-robot-dev): the ViSP parity tests are not built")
endif()
