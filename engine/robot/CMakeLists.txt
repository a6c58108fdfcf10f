# Robots: the model a URDF describes (links, joints, limits, inertias,
# collision shapes) and its kinematics (forward kinematics, geometric
# Jacobians; Eigen). URDF files are read by urdfdom, checked element by
# element with TinyXML for messages that name the line.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)
pkg_check_modules(CONSOLE_BRIDGE REQUIRED IMPORTED_TARGET console_bridge)

add_library(servosim_robot src/robot_model.cpp src/urdf.cpp)
add_library(servosim::robot ALIAS servosim_robot)
target_include_directories(servosim_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# servosim_scene for the error type and the file checks a scene's files share.
target_link_libraries(servosim_robot PUBLIC servosim_math servosim_scene
                      PRIVATE PkgConfig::URDFDOM PkgConfig::TINYXML PkgConfig::CONSOLE_BRIDGE)
servosim_defaults(servosim_robot)
