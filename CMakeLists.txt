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
option(POLYDEM_FUZZ "Build the libFuzzer harnesses under fuzz/ (clang only; instruments every library)" OFF)
set(POLYDEM_SANITIZE "" CACHE STRING
    "Sanitizers for every target, a list such as address;undefined or thread (see CMakePresets.json)")

# Determinism across thread counts relies on a fixed evaluation order, not on the compiler
# refusing to reassociate; -ffast-math would break both, so it is never used.
add_compile_options(-Wall -Wextra -Wpedantic)
if(POLYDEM_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizers apply to every target, so the libraries the tests and harnesses call are instrumented too.
# Any finding aborts (no recovery): a sanitizer report is a failed test, never a line in a log.
if(POLYDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POLYDEM_FUZZ needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++-14 "
                        "or use the fuzz preset")
  endif()
  if(NOT POLYDEM_SANITIZE)
    set(POLYDEM_SANITIZE address undefined)
  endif()
  # Coverage feedback for libFuzzer in every library; the harnesses add -fsanitize=fuzzer (the driver).
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(POLYDEM_SANITIZE)
  list(JOIN POLYDEM_SANITIZE "," polydem_sanitizers)
  add_compile_options(-fsanitize=${polydem_sanitizers} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${polydem_sanitizers})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
# VTK from ParaView's build: on Debian 12 libvtk9-dev conflicts with python3-paraview (which the
# pvpython pipelines need), and paraview-dev ships VTK 9.2's CMake package. Only the modules we use are linked.
find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOGeometry
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-5.11/vtk)

add_subdirectory(solver)
add_subdirectory(postproc)
add_subdirectory(tools)

# polydem-solve --version: the project version and the commit of the source tree when cmake configured it
# (a build of an unpacked archive has none).
find_package(Git QUIET)
set(POLYDEM_GIT_COMMIT "")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE POLYDEM_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
target_compile_definitions(polydem-solve PRIVATE POLYDEM_VERSION="${PROJECT_VERSION}")
# The commit is compiled into run.cpp alone (polydem::git_commit(): --version, run.json's provenance and
# the checkpoint header), so a new commit recompiles one file.
if(POLYDEM_GIT_COMMIT)
  set_property(SOURCE ${PROJECT_SOURCE_DIR}/solver/polydem/run.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/solver
               APPEND PROPERTY COMPILE_DEFINITIONS POLYDEM_GIT_COMMIT="${POLYDEM_GIT_COMMIT}")
endif()

if(POLYDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(POLYDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The fuzz harnesses: libFuzzer targets with POLYDEM_FUZZ, otherwise CTest replays of their corpus.
add_subdirectory(fuzz)
