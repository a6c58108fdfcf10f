# tests/render: the EGL renderer against the analytic pinhole projection and
# ray casts; skipped, with the reason, only where EGL cannot start. OpenCV
# writes the texture images (imgcodecs) and is an independent implementation
# of the lens model (calib3d).
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs calib3d)
servosim_add_test(render_test render_test.cpp LIBS servosim_render servosim_math opencv_core opencv_imgcodecs)
servosim_add_test(render_distortion_test distortion_test.cpp LIBS servosim_math opencv_core opencv_calib3d)
foreach(test render_test render_distortion_test)
  target_include_directories(${test} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endforeach()
# distortion.hpp is header-only: the test needs its include directory, not the renderer.
target_include_directories(render_distortion_test
                           PRIVATE $<TARGET_PROPERTY:servosim_render,INTERFACE_INCLUDE_DIRECTORIES>)
