cmake_minimum_required(VERSION 3.20)
project(polydem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(POLYDEM_NATIVE "Tune for the build machine (-march=native); off keeps binaries portable" OFF)
option(POLYDEM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(POLYDEM_BUILD_BENCH "Build the benchmark programs under bench/" ON)

# Determinism across thread counts relies on a fixed evaluation order, not on the compiler
# refusing to reassociate; -ffast-math would break both, so it is never used.
add_compile_options(-Wall -Wextra -Wpedantic)
if(POLYDEM_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
# VTK from ParaView's build: libvtk9-dev cannot be installed beside python3-paraview
# (see shared/reference/toolchain.md). Only the modules we use are linked.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOGeometry
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11/vtk)

add_subdirectory(solver)
add_subdirectory(postproc)
add_subdirectory(tools)

if(POLYDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(POLYDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
