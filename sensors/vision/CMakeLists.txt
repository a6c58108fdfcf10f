# servosim_vision: visual features measured from rendered pixels (dots, lines,
# moments, pose, homography), for sensor plugins in `rendered` mode. A static
# library with position-independent code: it is linked into plugins' shared
# libraries. OpenCV stays private: vision.hpp needs Eigen and the standard
# library only, so plugins compile without OpenCV's headers.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)

add_library(servosim_vision STATIC vision.cpp)
set_target_properties(servosim_vision PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(servosim_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(servosim_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(servosim_vision PUBLIC servosim_math PRIVATE opencv_core opencv_imgproc opencv_calib3d)
servosim_defaults(servosim_vision)
