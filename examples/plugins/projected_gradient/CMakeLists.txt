# An out-of-tree romopt plugin: an NLP solver built against the INSTALLED toolkit.
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<romopt prefix> && cmake --build build
#   ROMOPT_PLUGIN_PATH=$PWD/build romopt plugins --kind nlp_solver
cmake_minimum_required(VERSION 3.25)
project(romopt_example_solver LANGUAGES CXX)
find_package(romopt 0.1 REQUIRED)
romopt_add_plugin(NAME projected_gradient KIND nlp_solver SOURCES projected_gradient.cpp)
