add_library(servosim_math
  src/check.cpp
  src/linalg.cpp
  src/plane.cpp
  src/se3.cpp
  src/theta_u.cpp
  src/twist_transform.cpp
)
add_library(servosim::math ALIAS servosim_math)
target_include_directories(servosim_math PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(servosim_math PUBLIC Eigen3::Eigen)
target_compile_features(servosim_math PUBLIC cxx_std_17)
servosim_defaults(servosim_math)
servosim_restrict_links(servosim_math ALLOWED Eigen3::Eigen)
