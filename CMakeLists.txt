cmake_minimum_required(VERSION 3.25)
project(uniat VERSION 0.1.0 LANGUAGES CXX)

# uniat: a block adjustment built on Mark & Bauer's universal algorithm
# x'_k = G(F(U(X̄))) evaluated by one second-order Taylor form (../shared/DESIGN.md).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(CTest)

find_package(Ceres 2.1 REQUIRED)            # brings Eigen 3.4, SuiteSparse, glog, gflags
find_package(gflags REQUIRED)               # target `gflags`
find_package(nlohmann_json 3 REQUIRED)
# GeographicLib 2.1.2 on Debian ships only a find module.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib 2.1 REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# A fuzzing build (`make fuzz`, build-fuzz/): clang, the libraries the readers
# need (models, adjust, io) with -fsanitize=fuzzer-no-link,address,undefined
# and the libFuzzer targets of fuzz/; nothing else (apps, tests, plugins and
# benchmarks are not built).
option(UNIAT_FUZZ "Build only the reader libraries and the libFuzzer targets (clang)" OFF)
if(UNIAT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "UNIAT_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not "
                        "${CMAKE_CXX_COMPILER_ID}")
  endif()
  # -O1 and line tables keep the build cheap and the stacks readable;
  # assertions stay on (Eigen's bounds checks); UBSan aborts, so libFuzzer
  # keeps its input as a crash.
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only")
  add_compile_options(-fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(src)
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(src)
add_subdirectory(apps)
include(cmake/uniatInstall.cmake)  # install rules, find_package(uniat), ENABLE_EXPORTS of uniat
add_subdirectory(plugins)          # example plugins (docs/PLUGINS.md)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

option(UNIAT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
if(UNIAT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
