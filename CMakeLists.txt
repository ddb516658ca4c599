# dembeam — coupled DEM–beam simulator for laterally loaded piles in gravel.
# Top level: project, options, dependencies, subdirectories. Nothing else.
cmake_minimum_required(VERSION 3.20)
project(dembeam VERSION 0.3.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEMBEAM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEMBEAM_BUILD_BENCH "Build benchmarks (Google Benchmark)" ON)
option(DEMBEAM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(DEMBEAM_TSAN "Build with ThreadSanitizer" OFF)
option(DEMBEAM_FUZZ "Build libFuzzer targets (clang)" OFF)
option(DEMBEAM_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(DEMBEAM_PYTHON "Build the Python module dembeam (python/) when pybind11 is found" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DembeamOptions)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS kinsol ida nvecserial sunmatrixsparse sunlinsolklu)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

include(DembeamVersion)

if(DEMBEAM_PYTHON)
  include(DembeamPython)
endif()
if(DEMBEAM_PYTHON_FOUND)
  # the static libraries are linked into the module (a shared object) as well as the program
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(core)
add_subdirectory(beam)
add_subdirectory(dem)
add_subdirectory(coupling)
add_subdirectory(app)
add_subdirectory(tools)
if(DEMBEAM_PYTHON_FOUND)
  add_subdirectory(python)
endif()

if(DEMBEAM_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)  # bench/bench_beam (Google Benchmark); `dembeam bench` is app/cmd_bench
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

if(DEMBEAM_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  include(Catch)
  add_subdirectory(tests)
endif()

if(DEMBEAM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
