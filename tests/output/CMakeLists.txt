# tests/output
servosim_add_test(output_test
  run_log_test.cpp
  log_columns_test.cpp
  summary_test.cpp
  plots_test.cpp
  plot_process_test.cpp
  frames_test.cpp
  sweep_plots_test.cpp
  LIBS servosim_output)
# plot_process_test and sweep_plots_test reach the internal test hooks of engine/output/src.
target_include_directories(output_test PRIVATE ${PROJECT_SOURCE_DIR}/engine/output/src)
target_compile_definitions(output_test PRIVATE
  SERVOSIM_OUTPUT_TEST_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  SERVOSIM_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
# OpenCV only decodes the PNGs in plots_test and sweep_plots_test, to check what they draw.
find_package(OpenCV QUIET COMPONENTS core imgcodecs)
if(OpenCV_FOUND)
  target_link_libraries(output_test PRIVATE opencv_core opencv_imgcodecs)
  target_compile_definitions(output_test PRIVATE SERVOSIM_TEST_HAVE_OPENCV=1)
endif()
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(output_test PRIVATE nlohmann_json::nlohmann_json)
