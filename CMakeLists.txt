cmake_minimum_required(VERSION 3.25)
# C is enabled because find_package(HDF5) needs it.
project(floe VERSION 0.1.0 LANGUAGES C CXX)

option(FLOE_BUILD_TESTS "Build the doctest suites" ON)
option(FLOE_BUILD_BENCH "Build the Google Benchmark executables" ON)
option(FLOE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLOE_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
option(FLOE_FUZZ "Build the libFuzzer target of tests/fuzz (clang; instruments everything)" OFF)
option(FLOE_MPI "Build the MPI parts (OpenMPI, hypre): the distributed PPE solver and its test" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(TBB CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
if(FLOE_MPI)
  # OpenMPI and hypre from Debian (libopenmpi-dev, libhypre-dev: tools/install_deps.sh --mpi);
  # hypre ships no CMake package there, so its header and library are found by name.
  find_package(MPI REQUIRED COMPONENTS CXX)
  find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
  find_library(HYPRE_LIBRARY NAMES HYPRE REQUIRED)
endif()
find_package(fmt CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# One interface target carries the warning and sanitizer flags; every floe target links it.
add_library(floe_settings INTERFACE)
target_compile_options(floe_settings INTERFACE -Wall -Wextra -Wshadow -Wnon-virtual-dtor -pedantic)
if(FLOE_WARNINGS_AS_ERRORS)
  target_compile_options(floe_settings INTERFACE -Werror)
endif()
if(FLOE_SANITIZE)
  # -fno-sanitize=vptr: oneTBB 2021.8's flow graph downcasts task objects that live in its own
  # small-object pool ("downcast of address ... which does not point to an object of type
  # apply_body_task_bypass" in _flow_graph_impl.h); the vptr check cannot see their type. Every
  # other UBSan check stays on and fatal.
  target_compile_options(floe_settings INTERFACE -fsanitize=address,undefined -fno-sanitize=vptr
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(floe_settings INTERFACE -fsanitize=address,undefined)
  # Debug keeps -g and assertions; -O1 keeps the physics tests (Eigen at -O0 is ~100x slower)
  # inside CI's time budget without hiding anything the sanitizers look for.
  target_compile_options(floe_settings INTERFACE -O1)
endif()
if(FLOE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FLOE_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Coverage instrumentation for libFuzzer everywhere, the fuzzer's main only in the target;
  # AddressSanitizer and UndefinedBehaviorSanitizer as in FLOE_SANITIZE (vptr off for oneTBB).
  target_compile_options(floe_settings INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1)
  target_link_options(floe_settings INTERFACE -fsanitize=address,undefined)
endif()
# Release builds tune for the machine they run on only when asked (CI builds portable code).
set(FLOE_NATIVE OFF CACHE BOOL "Compile with -march=native")
if(FLOE_NATIVE)
  target_compile_options(floe_settings INTERFACE -march=native)
endif()

add_subdirectory(engine)
add_subdirectory(systems)
add_subdirectory(tools/floe)

if(FLOE_BUILD_TESTS)
  enable_testing()
  find_package(doctest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
if(FLOE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(FLOE_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(bench)
endif()
