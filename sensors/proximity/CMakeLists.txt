servosim_add_plugin(proximity SOURCES proximity.cpp)
