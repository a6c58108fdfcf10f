find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_executable(servosim main.cpp analyze_command.cpp output_dir.cpp run_frames.cpp run_outputs.cpp sweep_command.cpp
               sweep_mpi.cpp)
target_link_libraries(servosim PRIVATE servosim_host servosim_world servosim_render servosim_output CLI11::CLI11
                      opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(servosim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
servosim_defaults(servosim)
# `mpirun -n K servosim sweep` (docs/sweeps.md): OpenMPI from Debian (libopenmpi-dev). Without it the
# command still builds, and refuses to run under mpirun.
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(servosim PRIVATE MPI::MPI_C)
  set_source_files_properties(sweep_mpi.cpp PROPERTIES COMPILE_DEFINITIONS SERVOSIM_HAVE_MPI)
else()
  message(STATUS "MPI not found: servosim sweep runs on one machine only (install libopenmpi-dev for mpirun)")
endif()
# Built plugins land in ${CMAKE_BINARY_DIR}/plugins; the loader searches there
# when the program runs from this build tree.
set_target_properties(servosim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS servosim RUNTIME DESTINATION bin)
