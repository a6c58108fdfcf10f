# Each <concept>_test.cpp is its own test executable, paired with
# engine/vs/src/<concept>.cpp.
file(GLOB SERVOSIM_VS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS SERVOSIM_VS_TESTS)
  get_filename_component(name ${src} NAME_WE)
  servosim_add_test(vs_${name} ${src} LIBS servosim_vs)
endforeach()
