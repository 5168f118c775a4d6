cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's PCL config pulls in MPI's C interface.
project(posetriage VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSETRIAGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POSETRIAGE_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(POSETRIAGE_NATIVE "Compile with -march=native" OFF)
set(POSETRIAGE_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
option(POSETRIAGE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz.sh)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PosetriageWarnings)
include(${CMAKE_CURRENT_SOURCE_DIR}/third_party/dependencies.cmake)

# Git revision, recorded in every run's effective config: re-read at every build (not only when
# CMake configures), with "-dirty" for uncommitted changes; the header changes only with it.
add_custom_target(posetriage_revision ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/experiments/revision.hpp.in
          -DOUTPUT=${PROJECT_BINARY_DIR}/generated/experiments/revision.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/WriteRevision.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/experiments/revision.hpp
  COMMENT "git revision")

add_subdirectory(core)
add_subdirectory(scenes)
add_subdirectory(sim)
add_subdirectory(robot)
add_subdirectory(experiments)

if(POSETRIAGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POSETRIAGE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
