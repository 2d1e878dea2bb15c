# The benchmark scripts' own helpers (no binary needed).
add_test(NAME BenchNoise.VerdictOnlyWhenTheRunsDoNotOverlap
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/noise_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(BenchNoise.VerdictOnlyWhenTheRunsDoNotOverlap PROPERTIES TIMEOUT 60)
