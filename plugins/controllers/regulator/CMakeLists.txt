servosim_add_plugin(regulator SOURCES regulator.cpp)
