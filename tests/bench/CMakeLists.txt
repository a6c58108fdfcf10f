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
