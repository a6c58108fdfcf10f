servosim_add_plugin(pose3d SOURCES pose3d.cpp LIBS servosim_sensors_common)
