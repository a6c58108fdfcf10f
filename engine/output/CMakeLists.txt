# engine/output: what a run writes (log.csv, summary.json, PNG plots, camera frames and videos).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(nlohmann_json 3.10 REQUIRED)
# Frames: PNG encoding, drawing, and the built-in AVI/MJPEG writer (no FFmpeg needed).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)

add_library(servosim_output
  src/file_io.cpp
  src/run_log.cpp
  src/log_columns.cpp
  src/summary.cpp
  src/plots.cpp
  src/plot_process.cpp
  src/plplot_stream.cpp
  src/frames.cpp
  src/sweep_results.cpp
  src/sweep_plots.cpp
)
add_library(servosim::output ALIAS servosim_output)
target_include_directories(servosim_output PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# servosim_render for render::Frame (frames.hpp), defined before (engine/CMakeLists.txt).
target_link_libraries(servosim_output
  PUBLIC servosim_math servosim_render
  PRIVATE PkgConfig::PLPLOT nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
target_include_directories(servosim_output SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(servosim_output PUBLIC cxx_std_17)
servosim_defaults(servosim_output)
