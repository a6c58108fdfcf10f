# Google Benchmark targets: built with the project, never run as tests.
# Run them by hand: ./build/tests/bench/vs_bench, ./build/tests/bench/loop_bench
find_package(benchmark REQUIRED)

add_executable(vs_bench vs_bench.cpp)
target_link_libraries(vs_bench PRIVATE servosim_vs servosim_math benchmark::benchmark)
servosim_defaults(vs_bench)

add_executable(loop_bench loop_bench.cpp)
target_link_libraries(loop_bench PRIVATE servosim_host servosim_scene benchmark::benchmark)
target_compile_definitions(loop_bench PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
servosim_defaults(loop_bench)
add_dependencies(loop_bench camera_points regulator)

# Where ViSP is installed (cmake/ViSPReference.cmake), both benches also time
# ViSP doing the same work in the same run and print servosim / ViSP ratios;
# without it they build and run servosim's benchmarks alone.
if(SERVOSIM_HAVE_VISP)
  foreach(bench vs_bench loop_bench)
    target_link_libraries(${bench} PRIVATE servosim_visp_reference)
    target_compile_definitions(${bench} PRIVATE SERVOSIM_BENCH_VISP=1)
    target_include_directories(${bench} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # visp_square_task.hpp
  endforeach()
endif()

# The arm (tests/bench/arm_bench.cpp): servosim's physics step beside a bare
# btMultiBodyDynamicsWorld of the same arm, and the arm scene's real-time factor.
add_executable(arm_bench arm_bench.cpp)
target_link_libraries(arm_bench PRIVATE servosim_host servosim_world servosim_robot servosim_scene benchmark::benchmark
                      PkgConfig::BULLET)
target_compile_definitions(arm_bench PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
servosim_defaults(arm_bench)
add_dependencies(arm_bench camera_points regulator)

# Ray casts (tests/bench/ray_bench.cpp): 1000 rays through World::cast_ray
# beside the same rays through a bare btCollisionWorld, and 1000 beams through
# the proximity plugin.
add_executable(ray_bench ray_bench.cpp)
target_link_libraries(ray_bench PRIVATE servosim_host servosim_world servosim_scene benchmark::benchmark PkgConfig::BULLET)
servosim_defaults(ray_bench)
add_dependencies(ray_bench proximity regulator)

# Rendering (tests/bench/render_bench.cpp): a bare EGL program drawing the
# square scene's triangles beside servosim's renderer, the rendered dots
# found in its image, and a whole rendered 4-point run's real-time factor.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BENCH_EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(BENCH_OPENGL REQUIRED IMPORTED_TARGET opengl)
add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE servosim_host servosim_world servosim_scene servosim_render servosim_vision
                      benchmark::benchmark PkgConfig::BENCH_EGL PkgConfig::BENCH_OPENGL)
target_compile_definitions(render_bench PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(render_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
servosim_defaults(render_bench)
add_dependencies(render_bench camera_points regulator)

# Sweeps (tests/bench/sweep_bench.cpp): `servosim sweep` with 1 and 2 workers
# and under mpirun -n 2, in samples per second.
add_executable(sweep_bench sweep_bench.cpp)
target_compile_definitions(sweep_bench PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SERVOSIM_CLI="$<TARGET_FILE:servosim>")
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(sweep_bench PRIVATE SERVOSIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
servosim_defaults(sweep_bench)
add_dependencies(sweep_bench servosim camera_points regulator)
