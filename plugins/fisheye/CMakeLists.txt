# The fisheye plugin: one shared library, built against uniat's package.
cmake_minimum_required(VERSION 3.25)
project(uniat_fisheye LANGUAGES CXX)

# Out of tree: find the installed uniat (-DCMAKE_PREFIX_PATH=<its prefix>).
# Inside uniat's own build the target exists already.
if(NOT TARGET uniat::plugin_sdk)
  find_package(uniat REQUIRED)
endif()

add_library(uniat_fisheye MODULE fisheye_model.cc)
target_link_libraries(uniat_fisheye PRIVATE uniat::plugin_sdk)
