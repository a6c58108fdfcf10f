add_library(servosim_vs
  src/feature.cpp
)
add_library(servosim::vs ALIAS servosim_vs)
target_include_directories(servosim_vs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(servosim_vs PUBLIC servosim_math Eigen3::Eigen)
servosim_defaults(servosim_vs)
servosim_restrict_links(servosim_vs ALLOWED servosim_math Eigen3::Eigen)
