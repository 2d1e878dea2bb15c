add_library(polydem
  polydem/atomic_file.cpp
  polydem/broad_phase.cpp
  polydem/contact_table.cpp
  polydem/error.cpp
  polydem/fill.cpp
  polydem/frame_writer.cpp
  polydem/hopper_geometry.cpp
  polydem/integrator.cpp
  polydem/parallel.cpp
  polydem/profile.cpp
  polydem/run.cpp
  polydem/scene.cpp
  polydem/scene_loader.cpp
  polydem/solver.cpp
  polydem/mesh_file.cpp
  polydem/multi_sphere.cpp
  polydem/sphere_sphere.cpp
  polydem/sphere_wall.cpp
  polydem/wall_mesh.cpp
  polydem/polyhedron_shape.cpp
  polydem/common_plane.cpp
  polydem/contact_points.cpp
  polydem/patch_force.cpp
  polydem/polyhedron_pair.cpp
  polydem/polyhedron_wall.cpp
  polydem/sphere_polyhedron.cpp
  polydem/cluster_shape.cpp
)
target_include_directories(polydem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(polydem PRIVATE POLYDEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(polydem
  PUBLIC Eigen3::Eigen TBB::tbb
  PRIVATE Boost::program_options VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOGeometry)

add_executable(polydem-solve cli/polydem_solve.cpp)
target_link_libraries(polydem-solve PRIVATE polydem Boost::program_options)
