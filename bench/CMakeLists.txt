# Benchmarks are programs that print figures; none of them is a test.
add_executable(bench-sphere-hopper sphere_hopper.cpp)
target_link_libraries(bench-sphere-hopper PRIVATE polydem Boost::program_options)
target_compile_definitions(bench-sphere-hopper PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(bench-contact-kernel contact_kernel.cpp)
target_link_libraries(bench-contact-kernel PRIVATE polydem Boost::program_options)
