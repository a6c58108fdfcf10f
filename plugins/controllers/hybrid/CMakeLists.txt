servosim_add_plugin(hybrid SOURCES hybrid.cpp)
