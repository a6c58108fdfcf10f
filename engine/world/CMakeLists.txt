find_package(PkgConfig REQUIRED)
# Debian's double-precision Bullet (defines BT_USE_DOUBLE_PRECISION).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET GLOBAL bullet-float64)  # GLOBAL: tests/bench steps raw Bullet too
find_package(assimp REQUIRED)

add_library(servosim_world src/arm_multibody.cpp src/world.cpp src/world_model.cpp)
add_library(servosim::world ALIAS servosim_world)
target_include_directories(servosim_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(servosim_world PUBLIC servosim_robot servosim_scene servosim_math PRIVATE PkgConfig::BULLET assimp::assimp)
servosim_defaults(servosim_world)
