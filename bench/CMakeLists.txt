# Benchmarks are programs that print figures; none of them is a test.
add_executable(bench-sphere-hopper sphere_hopper.cpp)
target_link_libraries(bench-sphere-hopper PRIVATE polydem Boost::program_options)
target_compile_definitions(bench-sphere-hopper PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-contact-kernel contact_kernel.cpp)
target_link_libraries(bench-contact-kernel PRIVATE polydem Boost::program_options)

add_executable(bench-plane-query plane_query.cpp)
target_link_libraries(bench-plane-query PRIVATE polydem Boost::program_options VTK::CommonCore VTK::CommonDataModel
                      VTK::IOXML)
target_include_directories(bench-plane-query PRIVATE ${PROJECT_SOURCE_DIR}/tests/solver)
target_compile_definitions(bench-plane-query PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-state-hashes state_hashes.cpp)
target_link_libraries(bench-state-hashes PRIVATE polydem Boost::program_options)
target_compile_definitions(bench-state-hashes PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The same-law comparison with LIGGGHTS' model hertz (bench/liggghts_hertz/compare.py).
add_executable(bench-hertz-impact liggghts_hertz/hertz_impact.cpp)
target_link_libraries(bench-hertz-impact PRIVATE polydem Boost::program_options)

add_subdirectory(stress)

# The cost, and the state hash, of a fixed number of steps from a study run's checkpoint.
add_executable(bench-checkpoint-replay checkpoint_replay.cpp)
target_link_libraries(bench-checkpoint-replay PRIVATE polydem Boost::program_options)
