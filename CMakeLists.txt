cmake_minimum_required(VERSION 3.22)
project(uamp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Sequential manipulation planning for over-actuated aerial manipulators")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(UAMP_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(UAMP_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(UAMP_BUILD_PYTHON "Build the Python package (pybind11, Debian's python3) into <build>/python" ON)
option(UAMP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(UAMP_USE_CCACHE "Compile through ccache when it is installed" ON)
if(UAMP_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(UAMP_CCACHE_PROGRAM ccache)
  if(UAMP_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${UAMP_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${UAMP_CCACHE_PROGRAM})
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(Warnings)
include(DebugInfo)
include(Dependencies)
include(UampModule)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Where `package://uamp/...` resolves when UAMP_DATA_DIR is not set: the source tree.
set(UAMP_DATA_DIR "${PROJECT_SOURCE_DIR}" CACHE PATH "Root that package://uamp/ URIs resolve to")

# Dependency direction (planner/README.md; tests/layers checks it): the planner's libraries
# (model <- model_io <- collision <- planner); control needs only the model; sim needs control and
# the model (model_io for the scene); the benchmark suite (bench/suite) uses the planner; exec
# (execution with replanning) uses the planner and sim; proto above them; report (the HTML page)
# beside proto; server, cli and the Python module on top.
foreach(module planner control sim bench/suite exec proto report server cli python)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

if(UAMP_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(UAMP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
