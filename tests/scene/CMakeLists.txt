# Each <concept>_test.cpp is its own test executable.
file(GLOB SERVOSIM_SCENE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS SERVOSIM_SCENE_TESTS)
  get_filename_component(name ${src} NAME_WE)
  # servosim_sdk (headers only): its parameter parser reads back the text the loader writes.
  servosim_add_test(scene_${name} ${src} LIBS servosim_scene servosim_sdk)
  target_include_directories(scene_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
