# The stability stress benches of issue 10: programs that print tables, not tests.
function(polydem_stress_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE polydem Boost::program_options)
  target_compile_definitions(${name} PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

polydem_stress_bench(bench-stress-stable-step stable_step.cpp)
polydem_stress_bench(bench-stress-impact impact.cpp)
polydem_stress_bench(bench-stress-column column.cpp)
polydem_stress_bench(bench-stress-stiff-far stiff_far.cpp)
polydem_stress_bench(bench-stress-scaling scaling.cpp)
