# Tests of polydem_post against synthetic run directories written with VTK's own writer, so the reader is
# checked against files it did not produce itself.
include(GoogleTest)

# Every .cpp here belongs to the one postproc suite: a new file needs no edit.
file(GLOB POLYDEM_POST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(polydem_post_tests ${POLYDEM_POST_TEST_SOURCES})
# VTK's PNG reader checks the charts of polydem-post plot pixel by pixel.
target_link_libraries(polydem_post_tests PRIVATE polydem_post GTest::gtest_main VTK::IOImage)
# The CLI tests run the real executable, so they see exit codes and messages as a user does.
add_dependencies(polydem_post_tests polydem-post)
target_compile_definitions(polydem_post_tests PRIVATE POLYDEM_POST_EXECUTABLE="$<TARGET_FILE:polydem-post>")
gtest_discover_tests(polydem_post_tests)

# The study workflow end to end (study/Snakefile): three small runs of the quick configuration through
# the tables and plots, about a minute. Needs snakemake (scripts/setup-debian.sh installs it).
find_program(POLYDEM_SNAKEMAKE snakemake)
if(POLYDEM_SNAKEMAKE)
  add_test(NAME StudyWorkflow.QuickSubsetThroughTheTables
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study_quick_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:polydem-solve> $<TARGET_FILE:polydem-post> ${CMAKE_CURRENT_BINARY_DIR}/study_quick)
  set_tests_properties(StudyWorkflow.QuickSubsetThroughTheTables PROPERTIES LABELS study TIMEOUT 900)
  # A killed run resumed from its checkpoint by the workflow (study/solve_run.sh), about half a minute.
  add_test(NAME StudyWorkflow.KilledRunResumesFromItsCheckpoint
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study_resume_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:polydem-solve> $<TARGET_FILE:polydem-post> ${CMAKE_CURRENT_BINARY_DIR}/study_resume)
  set_tests_properties(StudyWorkflow.KilledRunResumesFromItsCheckpoint PROPERTIES LABELS study TIMEOUT 900)
  # The printed estimate's wall time (study/estimate.py needs PyYAML, which snakemake brings).
  add_test(NAME StudyWorkflow.EstimateDoesNotHalveASingleRun
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_estimate_test.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(StudyWorkflow.EstimateDoesNotHalveASingleRun PROPERTIES LABELS study TIMEOUT 60)
  # Where each run stands (study/status.py) for a run in every state the solver leaves.
  add_test(NAME StudyWorkflow.StatusTellsTheRunStatesApart
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_status_test.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(StudyWorkflow.StatusTellsTheRunStatesApart PROPERTIES LABELS study TIMEOUT 60)
else()
  message(STATUS "snakemake not found: the study workflow test is not registered")
endif()
# study/solve_run.sh refuses to run over an archived run (no snakemake needed: a stand-in solver).
add_test(NAME StudyWorkflow.ArchivedRunIsNotRunAgain
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study_archive_guard_test.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/study_archive_guard)
set_tests_properties(StudyWorkflow.ArchivedRunIsNotRunAgain PROPERTIES LABELS study TIMEOUT 60)

# Tables 4-6 of the archived study (study/results/full) recomputed in Python against polydem-post tables,
# and the committed tables against the tool's output from the committed runs; under a second.
add_test(NAME StudyTables.ArchivedStudyAgreesWithAnIndependentRecomputation
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_tables_crosscheck_test.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:polydem-post> ${CMAKE_CURRENT_BINARY_DIR}/study_tables_crosscheck)
set_tests_properties(StudyTables.ArchivedStudyAgreesWithAnIndependentRecomputation PROPERTIES TIMEOUT 60)

# study/flow_stop_replay.py (pvpython, VTK's Python modules) finds the solver's own flow stop in the frames
# of a small run, about five seconds.
find_program(POLYDEM_PVPYTHON pvpython)
if(POLYDEM_PVPYTHON)
  add_test(NAME StudyTools.FlowStopReplayFindsTheSolversStop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/flow_stop_replay_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:polydem-solve> ${POLYDEM_PVPYTHON} ${CMAKE_CURRENT_BINARY_DIR}/flow_stop_replay)
  set_tests_properties(StudyTools.FlowStopReplayFindsTheSolversStop PROPERTIES LABELS study TIMEOUT 300)
  # study/orientation_order.py (pvpython) on a frame of cubes whose orientations the test knows.
  add_test(NAME StudyTools.OrientationOrderCountsAlignedCubes
           COMMAND ${POLYDEM_PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/orientation_order_test.py ${PROJECT_SOURCE_DIR}
                   ${POLYDEM_PVPYTHON} ${CMAKE_CURRENT_BINARY_DIR}/orientation_order)
  set_tests_properties(StudyTools.OrientationOrderCountsAlignedCubes PROPERTIES LABELS study TIMEOUT 120)
else()
  message(STATUS "pvpython not found: the flow-stop replay test is not registered")
endif()
