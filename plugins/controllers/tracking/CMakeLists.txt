servosim_add_plugin(tracking SOURCES tracking.cpp)
