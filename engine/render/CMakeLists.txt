# The renderer: the only module that includes EGL/GL (docs/design.md, "Rendering").
find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
# GLVND's libOpenGL: the GL entry points without GLX, for a context made by EGL.
pkg_check_modules(OPENGL REQUIRED IMPORTED_TARGET opengl)
# Textures are decoded with OpenCV's imgcodecs; no OpenCV type in a public header.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(servosim_render src/egl_renderer.cpp src/lens_map.cpp src/projection.cpp src/texture.cpp
                            src/triangles.cpp)
add_library(servosim::render ALIAS servosim_render)
target_include_directories(servosim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(servosim_render SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(servosim_render PUBLIC servosim_math PRIVATE PkgConfig::EGL PkgConfig::OPENGL opencv_core
                                                                   opencv_imgproc opencv_imgcodecs)
servosim_defaults(servosim_render)
