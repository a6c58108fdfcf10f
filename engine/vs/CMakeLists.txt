# One concept per file: every src/*.cpp is part of the feature library.
file(GLOB SERVOSIM_VS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(servosim_vs ${SERVOSIM_VS_SOURCES})
add_library(servosim::vs ALIAS servosim_vs)
target_include_directories(servosim_vs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(servosim_vs PUBLIC servosim_math Eigen3::Eigen)
servosim_defaults(servosim_vs)
servosim_restrict_links(servosim_vs ALLOWED servosim_math Eigen3::Eigen)
