# One executable per suite keeps failures readable; all are registered with CTest.
# Every *_test.cpp here is a suite: a new file needs no edit.
file(GLOB POLYDEM_SOLVER_TEST_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} *_test.cpp)
set(POLYDEM_SOLVER_TESTS)
foreach(file IN LISTS POLYDEM_SOLVER_TEST_FILES)
  get_filename_component(name ${file} NAME_WE)
  list(APPEND POLYDEM_SOLVER_TESTS ${name})
endforeach()
foreach(name IN LISTS POLYDEM_SOLVER_TESTS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE polydem GTest::gtest_main VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                        VTK::IOGeometry)
  if(name STREQUAL "checkpoint_resume_test")
    # The fuzz seeds' scenes, from the harness's own list (fuzz/checkpoint_seed_scenes.hpp).
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
  endif()
  if(name STREQUAL "cluster_shape_test")
    target_link_libraries(${name} PRIVATE polydem-sphere-fit)  # the generator of the templates (tools/)
  endif()
  target_compile_definitions(${name} PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             POLYDEM_SOLVE_BIN="$<TARGET_FILE:polydem-solve>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# cmake --install and the installed solver finding its shapes from a relocated prefix (a few seconds).
add_test(NAME Install.RelocatedToolsFindTheShippedShapes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/install_check)
set_tests_properties(Install.RelocatedToolsFindTheShippedShapes PROPERTIES TIMEOUT 300)
