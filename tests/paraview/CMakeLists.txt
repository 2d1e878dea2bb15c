# The zones command and the ParaView pipelines (postproc/paraview/*.py), tested on small runs made here
# by polydem-solve; the render fixture makes its zone frames with `polydem-post zones`.
add_executable(zones_command_test zones_command_test.cpp ${PROJECT_SOURCE_DIR}/postproc/cli/zones_command.cpp
                                  ${PROJECT_SOURCE_DIR}/postproc/cli/command_line.cpp)
target_include_directories(zones_command_test PRIVATE ${PROJECT_SOURCE_DIR}/postproc/cli)
target_link_libraries(zones_command_test PRIVATE polydem_post Boost::program_options GTest::gtest_main)
target_compile_definitions(zones_command_test PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           POLYDEM_SOLVE_BIN="$<TARGET_FILE:polydem-solve>")
gtest_discover_tests(zones_command_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Headless rendering: ParaView's pvbatch on an Xvfb display (render_check.py starts its own).
find_program(POLYDEM_PVBATCH pvbatch)
find_program(POLYDEM_XVFB Xvfb)
find_package(Python3 COMPONENTS Interpreter)
if(POLYDEM_PVBATCH AND POLYDEM_XVFB AND Python3_Interpreter_FOUND)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/render)
  set(check ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/render_check.py --pvbatch ${POLYDEM_PVBATCH}
            --scripts ${PROJECT_SOURCE_DIR}/postproc/paraview --work ${work})
  add_test(NAME paraview_fixture_runs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/make_fixture_runs.py
                   --solve $<TARGET_FILE:polydem-solve> --post $<TARGET_FILE:polydem-post>
                   --scene ${PROJECT_SOURCE_DIR}/hoppers/design1.cfg --work ${work})
  set_tests_properties(paraview_fixture_runs PROPERTIES FIXTURES_SETUP paraview_runs LABELS paraview)
  add_test(NAME paraview_render COMMAND ${check})
  set_tests_properties(paraview_render PROPERTIES FIXTURES_REQUIRED paraview_runs LABELS paraview TIMEOUT 300)
else()
  message(STATUS "pvbatch, Xvfb or python3 not found: the ParaView render tests are not registered")
endif()
