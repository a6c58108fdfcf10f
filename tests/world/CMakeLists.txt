# tests/world: the Bullet world, checked against analytic ray-shape
# intersections and closed-form scripted motion.
servosim_add_test(world_test world_test.cpp LIBS servosim_world servosim_scene servosim_math)
target_compile_definitions(world_test PRIVATE SERVOSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
