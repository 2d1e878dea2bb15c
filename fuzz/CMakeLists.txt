# The fuzz harnesses (fuzz/README.md). Each target is one file *_fuzzer.cpp defining LLVMFuzzerTestOneInput
# and a seed corpus corpus/<target>/. With POLYDEM_FUZZ (clang) a target is a libFuzzer executable
# fuzz-<target>; otherwise it is linked with corpus_replay.cpp and CTest replays its corpus, so every
# build checks that the harnesses compile and accept their seeds.
#
# Solver targets link only polydem and postproc targets only polydem_post: both libraries define a
# polydem::InputError of their own, so no executable may link both.
set(POLYDEM_FUZZ_SOLVER_TARGETS scene_file scene_override obj_mesh stl_mesh cluster_file checkpoint_file)
set(POLYDEM_FUZZ_POST_TARGETS particle_frame mass_csv run_collection archived_run)

if(NOT POLYDEM_FUZZ AND NOT POLYDEM_BUILD_TESTS)
  return()
endif()

add_library(polydem_fuzz_input STATIC fuzz_input.cpp)
target_include_directories(polydem_fuzz_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(polydem_fuzz_input PUBLIC cxx_std_20)

add_library(polydem_fuzz_solver_checks STATIC scene_check.cpp mesh_check.cpp)
target_link_libraries(polydem_fuzz_solver_checks PUBLIC polydem polydem_fuzz_input VTK::CommonCore)
target_compile_definitions(polydem_fuzz_solver_checks PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(target IN LISTS POLYDEM_FUZZ_SOLVER_TARGETS POLYDEM_FUZZ_POST_TARGETS)
  set(exe fuzz-${target})
  if(POLYDEM_FUZZ)
    add_executable(${exe} ${target}_fuzzer.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} ${target}_fuzzer.cpp corpus_replay.cpp)
  endif()
  if(target IN_LIST POLYDEM_FUZZ_SOLVER_TARGETS)
    target_link_libraries(${exe} PRIVATE polydem_fuzz_solver_checks)
    # checkpoint_file loads the design-1 scenes its seeds were written for from the source tree.
    target_compile_definitions(${exe} PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  else()
    target_link_libraries(${exe} PRIVATE polydem_post polydem_fuzz_input)
  endif()
  if(POLYDEM_BUILD_TESTS)
    # A libFuzzer executable given a directory with -runs=0 runs each file once, as corpus_replay does.
    if(POLYDEM_FUZZ)
      add_test(NAME fuzz_corpus.${target} COMMAND ${exe} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    else()
      add_test(NAME fuzz_corpus.${target} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    endif()
    set_tests_properties(fuzz_corpus.${target} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
