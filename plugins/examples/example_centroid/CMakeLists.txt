# An out-of-tree servosim plugin: build it against an installed servosim,
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<servosim prefix>
#   cmake --build build
# and run a scene with SERVOSIM_PLUGIN_PATH=$PWD/build/plugins (or install
# it with the same prefix as servosim: <prefix>/lib/servosim/plugins).
cmake_minimum_required(VERSION 3.22)
project(example_centroid VERSION 1.0 LANGUAGES CXX)

find_package(servosim 0.1 REQUIRED)

servosim_add_plugin(example_centroid SOURCES example_centroid.cpp)
