# tests/fuzz: malformed variants of the shipped scenes (scene_mutator.hpp),
# deterministic from a seed, through the loader in process and through the
# real `servosim check` in child processes; and, in a sanitized clang build,
# a libFuzzer target for scene::load_scene_from_string.
add_library(servosim_fuzz_mutator STATIC scene_mutator.cpp)
target_include_directories(servosim_fuzz_mutator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
servosim_defaults(servosim_fuzz_mutator)

set(fuzz_defines SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SERVOSIM_CLI="$<TARGET_FILE:servosim>")

servosim_add_test(fuzz_scene_loader_fuzz_test scene_loader_fuzz_test.cpp LIBS servosim_fuzz_mutator servosim_scene)
target_compile_definitions(fuzz_scene_loader_fuzz_test PRIVATE ${fuzz_defines})

# The command loads every plugin the shipped scenes name.
servosim_add_test(fuzz_scene_fuzz_test scene_fuzz_test.cpp LIBS servosim_fuzz_mutator)
target_compile_definitions(fuzz_scene_fuzz_test PRIVATE ${fuzz_defines})
add_dependencies(fuzz_scene_fuzz_test servosim camera_points camera_lines camera_moments camera_sphere pose3d proximity
                 regulator tracking hybrid)

# libFuzzer: clang only, and only in the sanitizer configuration
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
#         -DCMAKE_BUILD_TYPE=Debug -DSERVOSIM_SANITIZE=ON
# The scene library's sources are compiled into the fuzzer again, with
# libFuzzer's coverage instrumentation (the servosim_scene the rest links
# stays uninstrumented). ctest runs it for 20 s from the shipped scenes.
if(SERVOSIM_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  get_target_property(scene_sources servosim_scene SOURCES)
  get_target_property(scene_dir servosim_scene SOURCE_DIR)
  list(TRANSFORM scene_sources PREPEND "${scene_dir}/")
  add_executable(scene_libfuzzer load_scene_fuzzer.cpp ${scene_sources})
  target_include_directories(scene_libfuzzer PRIVATE ${scene_dir}/include ${scene_dir}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(scene_libfuzzer PRIVATE servosim_math yaml-cpp)
  target_compile_options(scene_libfuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(scene_libfuzzer PRIVATE -fsanitize=fuzzer)
  servosim_defaults(scene_libfuzzer)

  # A fresh corpus per configure: libFuzzer adds what it finds to it.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/libfuzzer_corpus)
  file(GLOB seed_scenes ${PROJECT_SOURCE_DIR}/scenes/*.yaml ${PROJECT_SOURCE_DIR}/scenes/common/*.yaml
       ${PROJECT_SOURCE_DIR}/tests/host/scenes/*.yaml)
  file(MAKE_DIRECTORY ${corpus})
  file(COPY ${seed_scenes} DESTINATION ${corpus})
  add_test(NAME fuzz.libfuzzer_load_scene_from_string
           COMMAND scene_libfuzzer -max_total_time=20 -timeout=10 -rss_limit_mb=4096 -max_len=16384
                   -print_final_stats=1 ${corpus}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz.libfuzzer_load_scene_from_string PROPERTIES TIMEOUT 120)
  if(SERVOSIM_TEST_ENVIRONMENT)
    set_tests_properties(fuzz.libfuzzer_load_scene_from_string PROPERTIES ENVIRONMENT "${SERVOSIM_TEST_ENVIRONMENT}")
  endif()
elseif(SERVOSIM_SANITIZE)
  message(STATUS "servosim: the libFuzzer target needs clang (CMAKE_CXX_COMPILER=clang++); not built")
endif()
