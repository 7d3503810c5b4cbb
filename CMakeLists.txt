cmake_minimum_required(VERSION 3.25)
# C is required: Debian's VTK CMake config needs MPI's C target.
project(DrawerBench VERSION 0.1.0 DESCRIPTION "Teach a UR5 to open a drawer from one demonstration"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every executable lands in build/<preset>/bin (drawerctl, drawerbench, tests, benchmarks).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(DRAWERBENCH_WERROR "Treat warnings in DrawerBench's own code as errors" ON)
option(DRAWERBENCH_BUILD_TESTS "Build the test suite" ON)
option(DRAWERBENCH_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(DRAWERBENCH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(DRAWERBENCH_BUILD_GUI "Build the Qt6 widgets and the GUI tests" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(DrawerBenchOptions)
include(DrawerBenchDependencies)

enable_testing()

add_subdirectory(core)
add_subdirectory(resources)
if(DRAWERBENCH_BUILD_GUI)
  add_subdirectory(widgets)
endif()
add_subdirectory(app)
if(DRAWERBENCH_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DRAWERBENCH_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
include(DrawerBenchPackaging)
