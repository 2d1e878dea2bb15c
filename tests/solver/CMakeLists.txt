# One executable per suite keeps failures readable; all are registered with CTest.
set(POLYDEM_SOLVER_TESTS
  scene_loader_test
  wall_contact_test
  impact_test
  resting_test
  incline_test
  energy_test
  determinism_test
  output_test
  hopper_smoke_test
  cluster_dynamics_test
  cluster_hopper_test
  polyhedron_shape_test
  common_plane_test
  contact_points_test
  cluster_shape_test
  polyhedron_dynamics_test
  polyhedron_hopper_test
)
foreach(name IN LISTS POLYDEM_SOLVER_TESTS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE polydem GTest::gtest_main VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                        VTK::IOGeometry)
  target_compile_definitions(${name} PRIVATE POLYDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             POLYDEM_SOLVE_BIN="$<TARGET_FILE:polydem-solve>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
